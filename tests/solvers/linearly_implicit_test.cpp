#include "hilsim/solvers/linearly_implicit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::solvers {
namespace {

double error_at_1s(double h) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto integ = make_integrator(lag, SolverSettings{"linearly_implicit_euler", h});
  std::vector<double> x{0.0}, u{1.0};
  EXPECT_TRUE(integ->advance(0.0, 1.0, u, x).ok);
  return std::abs(x[0] - (1.0 - std::exp(-2.0)));
}

TEST(LinearlyImplicitEuler, ConvergesWithOrderOne) {
  EXPECT_NEAR(std::log2(error_at_1s(1e-3) / error_at_1s(5e-4)), 1.0, 0.05);
}

TEST(LinearlyImplicitEuler, StaysStableFarBeyondTheExplicitLimit) {
  // tau = 0.1 ms, step 10 ms: h / tau = 100, where explicit Euler diverges
  // (|1 - h/tau| = 99 per step) and the linearly implicit one settles.
  models::FirstOrderLag lag("lag", 1e-4, 0.0);
  std::vector<double> u{1.0};
  std::vector<double> x{0.0};
  auto implicit = make_integrator(lag, SolverSettings{"linearly_implicit_euler", 1e-2});
  ASSERT_TRUE(implicit->advance(0.0, 0.2, u, x).ok);
  EXPECT_NEAR(x[0], 1.0, 1e-9);
  std::vector<double> xe{0.0};
  auto explicit_euler = make_integrator(lag, SolverSettings{"euler", 1e-2});
  explicit_euler->advance(0.0, 0.2, u, xe);
  EXPECT_GT(std::abs(xe[0]), 1e6);
}

TEST(LinearlyImplicitEuler, RefreshesItsJacobianOnItsPolicy) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  SolverSettings s{"linearly_implicit_euler", 1e-3};
  s.jacobian_refresh = 10;
  auto integ = make_integrator(lag, s);
  std::vector<double> x{0.0}, u{1.0};
  ASSERT_TRUE(integ->advance(0.0, 0.1, u, x).ok);  // 100 steps
  EXPECT_EQ(integ->stats().steps, 100u);
  EXPECT_EQ(integ->stats().jacobian_evaluations, 10u);
  // each Jacobian of one state costs one extra evaluation; its step reuses f
  EXPECT_EQ(integ->stats().rhs_evaluations, 100u + 10u);
}

}  // namespace
}  // namespace hilsim::solvers
