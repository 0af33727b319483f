#include "hilsim/executive/coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_systems.hpp"
#include "two_lags_exact.hpp"

namespace hilsim::executive {
namespace {

constexpr double kTau = 0.5;

CoupledSystem two_lags(Coupling coupling, double h, const std::string& method = "euler",
                       bool monolithic = false, InputHold hold = InputHold::zero) {
  models::Model m = testing::two_lags_model(kTau);
  auto grouping = monolithic ? models::single_partition(m, "mono") : models::one_partition_per_component(m);
  std::vector<PartitionSetup> order;
  if (monolithic) order.push_back({"mono", {method, h}});
  else order = {{"lag1", {method, h}}, {"lag2", {method, h}}};
  return CoupledSystem(models::assemble(m, grouping), order, coupling, h, {{"lag1.u", 1.0}}, hold);
}

// Runs n steps and returns y1, y2 at t = n*h (the outputs of step n).
std::pair<double, double> run_steps(CoupledSystem& s, int n) {
  for (std::int64_t k = 0; k <= n; ++k)
    for (std::size_t i = 0; i < s.num_partitions(); ++i) s.step(i, k);
  if (s.num_partitions() == 1) return {s.outputs(0, n)[0], s.outputs(0, n)[1]};
  return {s.outputs(0, n)[0], s.outputs(1, n)[0]};
}

TEST(Coupling, StrictEqualsTheMonolithicModelExactly) {
  // Gauss-Seidel with lag1 first and Euler is the monolithic Euler scheme.
  auto strict = two_lags(Coupling::strict, 1e-2);
  auto mono = two_lags(Coupling::strict, 1e-2, "euler", true);
  auto [s1, s2] = run_steps(strict, 100);
  auto [m1, m2] = run_steps(mono, 100);
  EXPECT_EQ(s1, m1);
  EXPECT_EQ(s2, m2);
}

TEST(Coupling, RelaxedDelaysTheLinkedInputByOneStep) {
  // The paper: X2*(t+h) = X2*(t) + h F2(X2*(t), Y1*(t-h)).
  const double h = 0.1;
  auto relaxed = two_lags(Coupling::relaxed, h);
  run_steps(relaxed, 2);
  // by hand: y1 = 0, h/tau, ...; lag2 sees y1 one step late
  const double a = h / kTau;
  double x1 = 0, x2 = 0, y1_prev = 0;
  for (int k = 0; k <= 2; ++k) {
    double y1 = x1;
    double u2 = y1_prev;
    x1 += a * (1.0 - x1);
    x2 += a * (u2 - x2);
    y1_prev = y1;
  }
  EXPECT_DOUBLE_EQ(relaxed.state(1)[0], x2);
  EXPECT_DOUBLE_EQ(relaxed.state(0)[0], x1);
}

TEST(Coupling, PaperInequalityAtTwiceTheStep) {
  // Section 4.2, figure 4: strict coupling at 2h (Er°) against relaxed at h
  // (Er*), errors accumulated over the run: Er°(Y1) > Er*(Y1) and
  // Er°(Y2) < Er*(Y2). Measured here over the first second (the rise); over
  // 3 s and more the Y2 inequality reverses, as the delay error decays.
  for (double h : {1e-3, 1e-2, 5e-2}) {
    const int n = static_cast<int>(std::lround(0.5 / h));  // strict steps of 2h to t = 1 s
    auto strict = two_lags(Coupling::strict, 2 * h);
    auto relaxed = two_lags(Coupling::relaxed, h);
    double e_s1 = 0, e_s2 = 0, e_r1 = 0, e_r2 = 0;
    for (std::int64_t k = 0; k <= 2 * n; ++k) {
      const double t = static_cast<double>(k) * h;
      relaxed.step(0, k);
      relaxed.step(1, k);
      e_r1 += h * std::abs(relaxed.outputs(0, k)[0] - testing::lag1_exact(t, kTau));
      e_r2 += h * std::abs(relaxed.outputs(1, k)[0] - testing::lag2_exact(t, kTau));
      if (k % 2) continue;
      strict.step(0, k / 2);
      strict.step(1, k / 2);
      e_s1 += 2 * h * std::abs(strict.outputs(0, k / 2)[0] - testing::lag1_exact(t, kTau));
      e_s2 += 2 * h * std::abs(strict.outputs(1, k / 2)[0] - testing::lag2_exact(t, kTau));
    }
    EXPECT_GT(e_s1, e_r1) << "h = " << h;
    EXPECT_LT(e_s2, e_r2) << "h = " << h;
  }
}

// The first-order hold hands lag2 the line through lag1's last two
// outputs at the instant each was taken: under relaxed coupling y1_{k-1}
// extrapolated one step to t_k, under strict y1_k itself; the external
// input stays held. It removes most of the relaxed coupling's error.
class FirstOrderHold : public ::testing::TestWithParam<Coupling> {};

TEST_P(FirstOrderHold, ExtrapolatesAValueAlongItsLastTwoSamples) {
  const double h = 0.05;
  auto s = two_lags(GetParam(), h, "rk4", false, InputHold::first);
  const int lead = GetParam() == Coupling::relaxed ? 1 : 0;
  std::vector<double> y1;  // y1_k
  for (std::int64_t k = 0; k < 20; ++k) {
    s.step(0, k);
    s.step(1, k);
    y1.push_back(s.outputs(0, k)[0]);
    if (k < 3) continue;
    const double v = y1[k - lead], v_before = y1[k - lead - 1];
    EXPECT_DOUBLE_EQ(s.input_rates(1)[0], (v - v_before) / h) << k;
    EXPECT_DOUBLE_EQ(s.inputs(1)[0], v + lead * (v - v_before)) << k;
    EXPECT_EQ(s.input_rates(0)[0], 0.0);  // lag1.u, external
  }
}

TEST_P(FirstOrderHold, IsCloserToTheExactAnswerThanTheZeroOrderHold) {
  const double h = 0.05;
  auto error = [&](InputHold hold) {
    auto s = two_lags(GetParam(), h, "rk4", false, hold);
    double e = 0.0;
    for (std::int64_t k = 0; k <= 40; ++k) {
      s.step(0, k);
      s.step(1, k);
      e += std::abs(s.outputs(1, k)[0] - testing::lag2_exact(static_cast<double>(k) * h, kTau));
    }
    return e;
  };
  EXPECT_LT(error(InputHold::first), 0.2 * error(InputHold::zero));
}
INSTANTIATE_TEST_SUITE_P(Couplings, FirstOrderHold, ::testing::Values(Coupling::strict, Coupling::relaxed));

// The first step has one sample: its line is flat. A state saved under the
// zero-order hold carries the samples too, so a run continued from it under
// the first-order hold starts its lines from them, not from zero.
TEST(FirstOrderHold, StartsFlatAndContinuesFromTheSamplesOfASavedState) {
  const double h = 0.05;
  auto fresh = two_lags(Coupling::relaxed, h, "rk4", false, InputHold::first);
  fresh.step(0, 0);
  fresh.step(1, 0);
  EXPECT_EQ(fresh.input_rates(1)[0], 0.0);

  auto saved = two_lags(Coupling::relaxed, h, "rk4", false, InputHold::zero);
  std::vector<double> y1;
  for (std::int64_t k = 0; k < 10; ++k) {
    saved.step(0, k);
    saved.step(1, k);
    y1.push_back(saved.outputs(0, k)[0]);
  }
  saved.publish_end(0, 10);
  saved.publish_end(1, 10);
  auto continued = two_lags(Coupling::relaxed, h, "rk4", false, InputHold::first);
  continued.restore(saved.state_after(10), 10, h);
  continued.step(0, 0);
  continued.step(1, 0);  // the saved run's step 10: it reads y1_9, whose sample before was y1_8
  EXPECT_DOUBLE_EQ(continued.input_rates(1)[0], (y1[9] - y1[8]) / h);
  EXPECT_DOUBLE_EQ(continued.inputs(1)[0], y1[9] + (y1[9] - y1[8]));
}

TEST(Coupling, RejectsBadOrderAndMissingInputs) {
  models::Model m = testing::two_lags_model(kTau);
  auto a = models::assemble(m, models::one_partition_per_component(m));
  solvers::SolverSettings s{"euler", 1e-3};
  EXPECT_THROW(CoupledSystem(a, {{"lag1", s}}, Coupling::strict, 1e-3, {{"lag1.u", 1}}), std::invalid_argument);
  EXPECT_THROW(CoupledSystem(a, {{"lag1", s}, {"lag1", s}}, Coupling::strict, 1e-3, {{"lag1.u", 1}}),
               std::invalid_argument);
  EXPECT_THROW(CoupledSystem(a, {{"lag1", s}, {"lag2", s}}, Coupling::strict, 1e-3, {}), std::invalid_argument);
  EXPECT_THROW(CoupledSystem(a, {{"lag1", s}, {"lag2", s}}, Coupling::strict, 1e-3, {{"lag2.u", 1}}),
               std::invalid_argument);
  solvers::SolverSettings too_long{"euler", 2e-3};
  EXPECT_THROW(CoupledSystem(a, {{"lag1", too_long}, {"lag2", s}}, Coupling::strict, 1e-3, {{"lag1.u", 1}}),
               std::invalid_argument);
}

// A rate output with an integral crosses partitions as the integral's mean
// rate over the step: the sink receives exactly what the source sent, one
// step later under strict coupling and two under relaxed.
// Under the first-order hold too: each step's line is centred on the mean
// rate it read.
class AveragedLink : public ::testing::TestWithParam<std::tuple<Coupling, InputHold>> {};

TEST_P(AveragedLink, DeliversExactlyWhatWasSent) {
  models::Model m;
  m.components = {std::make_shared<testing::RateSource>(), std::make_shared<testing::Accumulator>()};
  m.connections = {{"source.rate", "sink.u"}};
  models::Assembly a = models::assemble(m, models::one_partition_per_component(m));
  ASSERT_EQ(a.links.size(), 1u);
  EXPECT_TRUE(a.links[0].average);
  const double h = 0.01;
  const auto [coupling, hold] = GetParam();
  CoupledSystem sys(std::move(a), {{"source", {"rk4", h}}, {"sink", {"rk4", h}}}, coupling, h, {}, hold);
  const int n = 200;
  std::vector<double> sent_by_step;  // X(t_k), the source's integral
  double steepest = 0.0;  // the sink's input rate: lines under the first-order hold
  for (std::int64_t k = 0; k <= n; ++k) {
    for (std::size_t i = 0; i < 2; ++i) sys.step(i, k);
    sent_by_step.push_back(sys.outputs(0, k)[1]);
    steepest = std::max(steepest, std::abs(sys.input_rates(1)[0]));
  }
  if (hold == InputHold::first) EXPECT_GT(steepest, 0.5);  // d/dt (1 + sin t) reaches 1
  else EXPECT_EQ(steepest, 0.0);
  const int lag = coupling == Coupling::strict ? 1 : 2;
  const double sent = sent_by_step[n - lag], received = sys.outputs(1, n)[0];
  EXPECT_GT(sent, 1.0);
  EXPECT_NEAR(received, sent, 1e-12);
}
INSTANTIATE_TEST_SUITE_P(Couplings, AveragedLink,
                         ::testing::Combine(::testing::Values(Coupling::strict, Coupling::relaxed),
                                            ::testing::Values(InputHold::zero, InputHold::first)));

TEST(AveragedLink, ASampledConnectionPassesTheRateItself) {
  models::Model m;
  m.components = {std::make_shared<testing::RateSource>(), std::make_shared<testing::Accumulator>()};
  m.connections = {{"source.rate", "sink.u", true}};
  models::Assembly a = models::assemble(m, models::one_partition_per_component(m));
  EXPECT_FALSE(a.links[0].average);
  CoupledSystem sys(std::move(a), {{"source", {"rk4", 0.01}}, {"sink", {"rk4", 0.01}}}, Coupling::relaxed, 0.01, {});
  sys.step(0, 0);
  sys.step(1, 0);
  sys.step(0, 1);
  sys.step(1, 1);
  EXPECT_DOUBLE_EQ(sys.inputs(1)[0], 1.0 + std::sin(0.0));  // y_0, read in step 1
}

}  // namespace
}  // namespace hilsim::executive
