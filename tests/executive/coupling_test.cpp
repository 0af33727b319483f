#include "hilsim/executive/coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "two_lags_exact.hpp"

namespace hilsim::executive {
namespace {

constexpr double kTau = 0.5;

CoupledSystem two_lags(Coupling coupling, double h, const std::string& method = "euler",
                       bool monolithic = false) {
  models::Model m = testing::two_lags_model(kTau);
  auto grouping = monolithic ? models::single_partition(m, "mono") : models::one_partition_per_component(m);
  std::vector<PartitionSetup> order;
  if (monolithic) order.push_back({"mono", {method, h}});
  else order = {{"lag1", {method, h}}, {"lag2", {method, h}}};
  return CoupledSystem(models::assemble(m, grouping), order, coupling, h, {{"lag1.u", 1.0}});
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

}  // namespace
}  // namespace hilsim::executive
