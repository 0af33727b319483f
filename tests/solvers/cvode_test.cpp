#include "hilsim/solvers/cvode_integrator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "hilsim/models/first_order_lag.hpp"
#include "test_systems.hpp"

namespace hilsim::solvers {
namespace {

TEST(Cvode, BdfSolvesRobertsonWithinTolerance) {
  testing::Robertson rob;
  SolverSettings s{"cvode_bdf", 10.0};
  s.rtol = 1e-4;
  s.atol = 1e-8;  // x nominal: cvRoberts_dns's 1e-8, 1e-14, 1e-6
  auto integ = make_integrator(rob, s);
  std::vector<double> y(3);
  rob.initial_state(y);
  // 0.4 s communication steps up to t = 40 s, as cvRoberts_dns's outputs.
  for (int k = 0; k < 100; ++k) ASSERT_TRUE(integ->advance(0.4 * k, 0.4 * (k + 1), {}, y).ok);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[i] / testing::Robertson::at_40s[i], 1.0, 2e-3) << "y" << i + 1;
  EXPECT_NEAR(y[0] + y[1] + y[2], 1.0, 1e-6);  // mass is conserved by the kinetics
  const SolverStats& st = integ->stats();
  EXPECT_GT(st.jacobian_evaluations, 0u);
  EXPECT_LT(st.steps, 2000u);  // stiff: an explicit method would need ~1e7 steps
  EXPECT_GT(st.max_step_s, 100 * st.min_step_s);
}

TEST(Cvode, SparseAndDenseLinearSolversGiveTheSameRobertson) {
  testing::Robertson rob;
  std::vector<std::vector<double>> y;
  for (const char* linear_solver : {"klu", "dense"}) {
    SolverSettings s{"cvode_bdf", 10.0};
    s.rtol = 1e-6;
    s.atol = 1e-10;
    s.linear_solver = linear_solver;
    auto integ = make_integrator(rob, s);
    y.emplace_back(3);
    rob.initial_state(y.back());
    for (int k = 0; k < 100; ++k) ASSERT_TRUE(integ->advance(0.4 * k, 0.4 * (k + 1), {}, y.back()).ok) << linear_solver;
  }
  // Two answers to rtol 1e-6 whose step sequences part at the LU's
  // rounding: they agree to the global error's size, a few rtol.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(y[0][i] / y[1][i], 1.0, 1e-5) << "y" << i + 1;
}

// The lag (tau 0.5 s, from x0) over 20 communication steps of 0.1 s, its
// input u_k = input(k) held over step k; the end state against the exact
// one, and the statistics.
template <typename Input>
std::pair<double, SolverStats> lag_over_steps(SolverSettings s, double x0, Input&& input) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto integ = make_integrator(lag, s);
  std::vector<double> x{x0}, u{0.0};
  double exact = x0;
  for (int k = 0; k < 20; ++k) {
    u[0] = input(k);
    EXPECT_TRUE(integ->advance(0.1 * k, 0.1 * (k + 1), u, x).ok);
    exact = u[0] + (exact - u[0]) * std::exp(-0.1 / 0.5);
  }
  return {x[0] - exact, integ->stats()};
}

TEST(Cvode, ARestartReusesTheLastJacobianWhileItIsYoungerThanItsMaxAge) {
  // The lag's input changes at every boundary: each advance restarts.
  auto run = [](long max_age) {
    SolverSettings s{"cvode_bdf", 0.1};
    s.rtol = 1e-9;
    s.atol = 1e-11;
    s.jacobian_max_age = max_age;
    const auto [error, stats] = lag_over_steps(s, 0.0, [](int k) { return k % 2 ? 0.0 : 1.0; });
    EXPECT_NEAR(error, 0.0, 1e-7) << "max age " << max_age;
    return stats;
  };
  const SolverStats young = run(50), fresh = run(0);
  EXPECT_GT(young.jacobians_reused, 0u);
  EXPECT_LT(young.jacobian_evaluations, fresh.jacobian_evaluations);
  EXPECT_EQ(fresh.jacobians_reused, 0u);
}

TEST(Cvode, ASampleCrossingKeepsTheHistoryAndARestartCrossingDoesNot) {
  // s = sin(t) over 20 s in 1 s advances: 7 crossings of s = 0.5, each
  // counted into held states. Declared sample, CVODE goes on with its
  // order and step size; declared restart, it starts again at order 1
  // each time. (Boundaries with no new inputs restart nothing.)
  using testing::CrossingCounter;
  auto run = [](models::EventKind kind, double bump) {
    CrossingCounter counter;
    counter.kind = kind;
    counter.bump = bump;
    SolverSettings s{"cvode_bdf", 1.0};
    s.rtol = 1e-8;
    s.atol = 1e-10;
    auto integ = make_integrator(counter, s);
    std::vector<double> x(6);
    counter.initial_state(x);
    for (int k = 0; k < 20; ++k) EXPECT_TRUE(integ->advance(k, k + 1.0, {}, x).ok);
    return std::pair{x, integ->stats()};
  };
  const auto [x_sample, sample] = run(models::EventKind::sample, 0.0);
  const auto [x_restart, restart] = run(models::EventKind::restart, 0.0);
  for (const auto& [x, st] : {std::pair{x_sample, sample}, std::pair{x_restart, restart}}) {
    EXPECT_NEAR(x[CrossingCounter::s], std::sin(20.0), 1e-6);
    EXPECT_EQ(x[CrossingCounter::rising], 4.0);
    EXPECT_EQ(x[CrossingCounter::falling], 3.0);
    EXPECT_NEAR(x[CrossingCounter::t_rising], 6 * M_PI + M_PI / 6, 1e-6);  // the last rising crossing's time
    EXPECT_NEAR(x[CrossingCounter::g_rising], 0.0, 1e-6);
    EXPECT_EQ(st.events_located, 7u);
  }
  EXPECT_EQ(sample.restarts, 0u);
  EXPECT_EQ(sample.events_without_restart, 7u);
  EXPECT_EQ(restart.restarts, 7u);
  EXPECT_EQ(restart.events_without_restart, 0u);
  EXPECT_LT(sample.steps, restart.steps);  // no climb from order 1 and a tiny first step after each
  // An update that moves an integrated state after all is caught, and restarts.
  const auto [x_bumped, bumped] = run(models::EventKind::sample, 0.01);
  EXPECT_EQ(bumped.events_without_restart, 0u);
  EXPECT_EQ(bumped.restarts, bumped.events_located);
}

TEST(Cvode, AnInputThatMovesLessThanTheRestartThresholdDoesNotRestart) {
  // The lag's input creeps up by 0.1 % per boundary: under a 1 % threshold
  // CVODE strides on, at 0 it restarts at every boundary; both follow it.
  auto run = [](double threshold) {
    SolverSettings s{"cvode_bdf", 0.1};
    s.rtol = 1e-8;
    s.atol = 1e-10;
    s.input_restart_threshold = threshold;
    return lag_over_steps(s, 1.0, [](int k) { return std::pow(1.001, k); });
  };
  const auto [error_stride, stride] = run(0.01);
  const auto [error_every, every] = run(0.0);
  EXPECT_EQ(stride.restarts, 0u);
  EXPECT_EQ(every.restarts, 19u);
  EXPECT_NEAR(error_every, 0.0, 1e-7);
  EXPECT_NEAR(error_stride, 0.0, 1e-4);  // what striding over the input's steps costs, here
}

TEST(Cvode, AFirstOrderHoldStridesOverTheBoundariesWhereAZeroOrderHoldRestarts) {
  // The lag's input rises along a line. Held constant over each advance it
  // jumps at every boundary and CVODE restarts there; handed on as lines
  // that meet (to rounding) it is continuous and CVODE goes on.
  auto run = [](bool first_order) {
    models::FirstOrderLag lag("lag", 0.5, 0.0);
    SolverSettings s{"cvode_bdf", 0.1};
    s.rtol = 1e-8;
    s.atol = 1e-10;
    s.input_restart_threshold = 1e-9;
    auto integ = make_integrator(lag, s);
    std::vector<double> x{0.0}, u{0.0}, du{2.0};
    for (int k = 0; k < 20; ++k) {
      u[0] = 1.0 + 0.2 * k;
      EXPECT_TRUE(integ->advance(0.1 * k, 0.1 * (k + 1), u, x, first_order ? du : std::vector<double>{}).ok);
    }
    return integ->stats();
  };
  const SolverStats line = run(true), held = run(false);
  EXPECT_EQ(line.restarts, 0u);
  EXPECT_EQ(held.restarts, 19u);
  EXPECT_LT(line.steps, held.steps);
}

TEST(Cvode, TheRestartThresholdMeasuresAnInputAgainstTheLargestItHasBeen) {
  // A pulse train: 0 on even steps, 1 on odd ones, then a creep of 0.1 %
  // near zero. Against its own size (0) every creep would restart; against
  // the largest it has been (1) none does under a 1 % threshold.
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  SolverSettings s{"cvode_bdf", 0.1};
  s.input_restart_threshold = 0.01;
  auto integ = make_integrator(lag, s);
  std::vector<double> x{0.0}, u{1.0};
  ASSERT_TRUE(integ->advance(0.0, 0.1, u, x).ok);
  u[0] = 0.0;
  ASSERT_TRUE(integ->advance(0.1, 0.2, u, x).ok);
  const auto restarts = integ->stats().restarts;  // the drop from 1 to 0
  EXPECT_EQ(restarts, 1u);
  for (int k = 2; k < 10; ++k) {
    u[0] += 1e-3;
    ASSERT_TRUE(integ->advance(0.1 * k, 0.1 * (k + 1), u, x).ok);
  }
  EXPECT_EQ(integ->stats().restarts, restarts);
}

TEST(Cvode, AdamsSolvesANonStiffProblemWithoutAJacobian) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  SolverSettings s{"cvode_adams", 1.0};
  s.rtol = 1e-8;
  s.atol = 1e-10;
  auto integ = make_integrator(lag, s);
  std::vector<double> x{0.0}, u{1.0};
  ASSERT_TRUE(integ->advance(0.0, 1.0, u, x).ok);
  EXPECT_NEAR(x[0], 1.0 - std::exp(-2.0), 1e-7);
  EXPECT_EQ(integ->stats().jacobian_evaluations, 0u);
}

TEST(Cvode, AnInputStepAtABoundaryRestartsTheIntegration) {
  // The lag's input switches 1 -> 0 at t = 1: the zero-order hold makes
  // the right-hand side jump there, and the answer is still exact.
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  SolverSettings s{"cvode_bdf", 1.0};
  s.rtol = 1e-9;
  s.atol = 1e-11;
  auto integ = make_integrator(lag, s);
  std::vector<double> x{0.0}, on{1.0}, off{0.0};
  ASSERT_TRUE(integ->advance(0.0, 1.0, on, x).ok);
  ASSERT_TRUE(integ->advance(1.0, 2.0, off, x).ok);
  EXPECT_NEAR(x[0], (1.0 - std::exp(-2.0)) * std::exp(-2.0), 1e-7);
}

TEST(Cvode, AFailureReturnsItsFlagAndMessageAndKeepsTheLastState) {
  testing::FiniteEscape escape;
  auto integ = make_integrator(escape, SolverSettings{"cvode_bdf", 0.1});
  std::vector<double> x{1.0};
  StepResult r;
  double t = 0.0;
  for (int k = 0; k < 20 && r.ok; ++k, t += 0.1) r = integ->advance(t, t + 0.1, {}, x);
  ASSERT_FALSE(r.ok);
  EXPECT_LT(r.flag, 0);
  EXPECT_GT(std::strlen(r.message), 0u);
  EXPECT_NEAR(t, 1.0, 0.1 + 1e-9);  // it got as far as the escape
  EXPECT_GT(x[0], 5.0);              // the state reached before the failure
  EXPECT_TRUE(std::isfinite(x[0]));
}

TEST(Cvode, MaxStepsBoundsTheWorkOfOneCommunicationStep) {
  models::FirstOrderLag lag("lag", 1e-4, 0.0);  // fast: many steps per 10 ms
  SolverSettings s{"cvode_adams", 1e-2};
  s.max_steps = 3;
  s.rtol = 1e-10;
  auto integ = make_integrator(lag, s);
  std::vector<double> x{0.0}, u{1.0};
  const StepResult r = integ->advance(0.0, 1e-2, u, x);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(std::string(r.message).find("max_steps"), std::string::npos) << r.message;
  EXPECT_EQ(integ->stats().steps, 3u);
}

}  // namespace
}  // namespace hilsim::solvers
