// One suite over every solver: events mean the same whichever integrates,
// and all agree on the seed paper's two lags.
#include "hilsim/solvers/integrator.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "hilsim/models/diagram.hpp"
#include "hilsim/models/first_order_lag.hpp"
#include "test_systems.hpp"
#include "two_lags_exact.hpp"

namespace hilsim::solvers {
namespace {

class EverySolver : public ::testing::TestWithParam<const char*> {
 protected:
  std::string method() const { return GetParam(); }
  bool fixed_step() const { return method() == "euler" || method() == "rk4" || method() == "linearly_implicit_euler"; }
  // Error level to expect from this method at a 0.1 s step / tolerance 1e-8.
  double tolerance() const { return method() == "euler" || method() == "linearly_implicit_euler" ? 2e-2 : 1e-4; }
};

TEST_P(EverySolver, LocatesACrossingAndAppliesTheUpdateOnce) {
  using testing::CrossingCounter;
  CrossingCounter counter;
  SolverSettings s{method(), 0.1};
  s.rtol = 1e-8;
  s.atol = 1e-10;
  auto integ = make_integrator(counter, s);
  std::vector<double> x(counter.num_states(), 0.0), u;
  // Several communication steps, so crossings must also survive the
  // boundaries between advance() calls.
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(integ->advance(0.1 * k, 0.1 * (k + 1), u, x).ok);
  EXPECT_EQ(x[CrossingCounter::rising], 1.0);
  EXPECT_EQ(x[CrossingCounter::falling], 1.0);
  EXPECT_EQ(integ->stats().events_located, 2u);
  // Applied at the method's own crossing or just past it: fixed step to
  // 1e-3 of its 0.1 s step (g' <= 1), CVODE to its root tolerance.
  EXPECT_GE(x[CrossingCounter::g_rising], 0.0);
  EXPECT_LE(x[CrossingCounter::g_rising], 1e-4);
  EXPECT_NEAR(x[CrossingCounter::t_rising], std::numbers::pi / 6.0, tolerance());
}

// Inputs on a line, u(t) = a + b t, handed to each advance as its value at
// the advance's start and its slope (a first-order hold): every method
// follows the lag's exact answer to that input, and the zero-order hold of
// the same samples falls behind it.
TEST_P(EverySolver, FollowsAFirstOrderHoldOfItsInputs) {
  constexpr double tau = 0.5, a = 1.0, b = 2.0;
  auto error_at_1s = [&](bool first_order) {
    models::FirstOrderLag lag("lag", tau, 0.0);
    SolverSettings s{method(), 0.01};  // steps inside each advance: they see the line move
    s.rtol = 1e-8;
    s.atol = 1e-10;
    auto integ = make_integrator(lag, s);
    std::vector<double> x{0.0}, u{0.0}, du{b};
    for (int k = 0; k < 10; ++k) {
      u[0] = a + b * 0.1 * k;
      EXPECT_TRUE(integ->advance(0.1 * k, 0.1 * (k + 1), u, x, first_order ? du : std::vector<double>{}).ok);
    }
    const double exact = a + b * (1.0 - tau) + (b * tau - a) * std::exp(-1.0 / tau);
    return std::abs(x[0] - exact);
  };
  const double first = error_at_1s(true), zero = error_at_1s(false);
  EXPECT_LT(first, tolerance());
  EXPECT_GT(zero, 0.05);  // the held input is up to 0.2 behind the line
}

// An indicator and an update that read the input: g = u - 1.5 with u on a
// line crosses inside an advance, and the update records when; the
// integral of u is a state. A time event at 0.33 s (an update of nothing)
// splits the advance: the line must go on from the advance's start.
class InputCrossing final : public models::Subsystem {
 public:
  std::string_view name() const override { return "input_crossing"; }
  std::span<const models::Port> states() const override { return states_; }
  std::span<const models::Port> inputs() const override { return inputs_; }
  std::span<const models::Port> outputs() const override { return {}; }
  std::size_t num_event_indicators() const override { return 1; }
  bool has_direct_feedthrough() const override { return false; }
  void initial_state(std::span<double> x) const override { x[0] = 0.0, x[1] = -1.0; }
  void derivatives(double, std::span<const double>, std::span<const double> u, std::span<double> dx) const override {
    dx[0] = u[0], dx[1] = 0.0;
  }
  void outputs(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void event_indicators(double, std::span<const double>, std::span<const double> u, std::span<double> g) const override {
    g[0] = u[0] - 1.5;
  }
  void discrete_update(double t, std::span<double> x, std::span<const double> u,
                       std::span<const models::Crossing> crossed) const override {
    if (crossed[0] == models::Crossing::rising) x[1] = t, u_at_crossing = u[0];
    if (t >= time_event_s) time_event_s = models::kNoEvent;
  }
  double next_time_event_s() const override { return time_event_s; }
  mutable double time_event_s = 0.33, u_at_crossing = 0.0;

 private:
  std::array<models::Port, 2> states_{{{"integral", "1"}, {"t_cross", "s", "", 1.0, std::nullopt, true}}};
  std::array<models::Port, 1> inputs_{{{"u", "1"}}};
};

TEST_P(EverySolver, EventsAndUpdatesSeeTheInputsOnTheirLine) {
  // u(t) = 1 + t over one advance of 1 s: it crosses 1.5 at t = 0.5.
  InputCrossing system;
  SolverSettings s{method(), 0.01};
  s.rtol = 1e-8;
  s.atol = 1e-10;
  auto integ = make_integrator(system, s);
  std::vector<double> x(2), u{1.0}, du{1.0};
  system.initial_state(x);
  ASSERT_TRUE(integ->advance(0.0, 1.0, u, x, du).ok);
  EXPECT_EQ(integ->stats().events_located, 2u);  // the crossing and the time event
  EXPECT_NEAR(x[1], 0.5, 1e-4);
  EXPECT_NEAR(system.u_at_crossing, 1.5, 1e-4);
  EXPECT_NEAR(x[0], 1.5, 10 * tolerance());  // the integral of 1 + t over [0, 1]
}

// A falling crossing a hair after a step's start, of an indicator that is
// exactly zero around it (its rounding; zero counts as the positive side),
// is located like any other: to 1e-3 of a fixed step, not applied a whole
// step late.
TEST_P(EverySolver, LocatesACrossingJustAfterAStepStarts) {
  using testing::CrossingCounter;
  CrossingCounter counter;
  counter.quantum = 1e-12;
  SolverSettings s{method(), 0.1};
  s.rtol = 1e-8;
  s.atol = 1e-10;
  auto integ = make_integrator(counter, s);
  const double t_cross = 5.0 * std::numbers::pi / 6.0, t0 = t_cross - 1e-9;  // s = sin(t) falls through 0.5
  std::vector<double> x(counter.num_states(), 0.0), u;
  x[CrossingCounter::s] = std::sin(t0);
  ASSERT_TRUE(integ->advance(t0, t0 + 1.0, u, x).ok);
  EXPECT_EQ(x[CrossingCounter::falling], 1.0);
  EXPECT_GE(x[CrossingCounter::t_falling], t_cross - 1e-9);
  EXPECT_LE(x[CrossingCounter::t_falling], t_cross + 1e-4);
}

TEST_P(EverySolver, AgreesWithTheExactTwoLags) {
  // U -> lag1 -> lag2, unit step, tau = 0.5 s, one diagram, to t = 2 s.
  models::Model m = testing::two_lags_model(0.5);
  models::Diagram d("lags", m.components, {{0, 0, 1, 0}});
  SolverSettings s{method(), fixed_step() ? 1e-3 : 1e-2};
  s.rtol = 1e-8;
  s.atol = 1e-10;
  auto integ = make_integrator(d, s);
  std::vector<double> x(2, 0.0), u{1.0};
  for (int k = 0; k < 200; ++k) ASSERT_TRUE(integ->advance(0.01 * k, 0.01 * (k + 1), u, x).ok);
  const double tol = fixed_step() && method() != "rk4" ? 2e-3 : 1e-6;
  EXPECT_NEAR(x[0], testing::lag1_exact(2.0, 0.5), tol);
  EXPECT_NEAR(x[1], testing::lag2_exact(2.0, 0.5), tol);
  EXPECT_GT(integ->stats().steps, 0u);
  EXPECT_GE(integ->stats().rhs_evaluations, integ->stats().steps);
  EXPECT_LE(integ->stats().max_step_s, s.step_s * (1 + 1e-12));
  EXPECT_GT(integ->stats().min_step_s, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, EverySolver,
                         ::testing::Values("euler", "rk4", "linearly_implicit_euler", "cvode_bdf", "cvode_adams"),
                         [](const auto& info) { return std::string(info.param); });

// Time events stop every solver exactly where they are due, inside a
// communication step; the events happen once each.
TEST_P(EverySolver, StopsAtEachTimeEventTheSubsystemSchedules) {
  using testing::Scheduler;
  Scheduler s(0.3);
  auto integ = make_integrator(s, {method(), 0.07, 1e-8, 1e-8});
  std::vector<double> x(s.num_states()), u;
  s.initial_state(x);
  // 0.25 s steps: each event falls inside one (0.3, 0.6, 0.9), none on a boundary.
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(integ->advance(0.25 * k, 0.25 * (k + 1), u, x).ok);
  EXPECT_EQ(x[Scheduler::count], 3.0);  // 0.3, 0.6, 0.9
  EXPECT_NEAR(x[Scheduler::t_last], 0.9, 1e-12);
  EXPECT_NEAR(x[Scheduler::clock], 1.0, 1e-9);
  EXPECT_EQ(integ->stats().events_located, 3u);
}

// A step event is asked after every accepted step and applied where asked;
// a failure() the subsystem reports fails the step with its text; a
// terminate request ends the advance cleanly.
TEST_P(EverySolver, AsksForStepEventsAndHonoursFailureAndTermination) {
  using testing::Scheduler;
  Scheduler steps(10.0, 0.25);
  auto integ = make_integrator(steps, {method(), 0.05, 1e-8, 1e-8});
  std::vector<double> x(steps.num_states()), u;
  steps.initial_state(x);
  ASSERT_TRUE(integ->advance(0.0, 1.0, u, x).ok);
  EXPECT_EQ(x[Scheduler::steps_asked], 1.0);
  EXPECT_GE(steps.steps_completed, static_cast<long>(integ->stats().steps));  // once per accepted step

  Scheduler failing(10.0, models::kNoEvent, 0.5);
  auto f = make_integrator(failing, {method(), 0.05, 1e-8, 1e-8});
  failing.initial_state(x);
  ASSERT_TRUE(f->advance(0.0, 0.4, u, x).ok);
  const StepResult r = f->advance(0.4, 0.8, u, x);
  EXPECT_FALSE(r.ok);
  EXPECT_STREQ(r.message, "the scheduler failed");

  Scheduler ending(0.3, models::kNoEvent, models::kNoEvent, 0.5);
  auto e = make_integrator(ending, {method(), 0.05, 1e-8, 1e-8});
  ending.initial_state(x);
  StepResult first = e->advance(0.0, 0.5, u, x);
  EXPECT_TRUE(first.ok && !first.terminated);
  const StepResult last = e->advance(0.5, 1.0, u, x);  // the event at 0.6 asks to end
  EXPECT_TRUE(last.ok);
  EXPECT_TRUE(last.terminated);
  EXPECT_NEAR(x[Scheduler::t_last], 0.6, 1e-12);
}

TEST(Solvers, KnownMethodsAreAllConstructible) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  for (const auto& m : known_methods()) EXPECT_NO_THROW(make_integrator(lag, SolverSettings{m, 1e-3})) << m;
}

TEST(Solvers, BadSettingsAreRejectedNamingTheSetting) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto message = [&](SolverSettings s) {
    try {
      make_integrator(lag, s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"rk5", 1e-3}).find("unknown solver 'rk5'"), std::string::npos);
  EXPECT_NE(message({"rk4", 0.0}).find("step_s"), std::string::npos);
  SolverSettings s{"cvode_bdf", 1e-3};
  s.rtol = 0.0;
  EXPECT_NE(message(s).find("rtol"), std::string::npos);
  s.rtol = 1e-4;
  s.atol = -1.0;
  EXPECT_NE(message(s).find("atol"), std::string::npos);
  s.atol = 1e-4;
  s.linear_solver = "lapack";
  EXPECT_NE(message(s).find("linear_solver must be dense or klu, not 'lapack'"), std::string::npos);
  s.linear_solver = "klu";
  s.jacobian_max_age = -1;
  EXPECT_NE(message(s).find("jacobian_max_age"), std::string::npos);
}

}  // namespace
}  // namespace hilsim::solvers
