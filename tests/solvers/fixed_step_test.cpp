#include "hilsim/solvers/fixed_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::solvers {
namespace {

// Global error at t = 1 s of x' = (u - x)/tau, x(0) = 0, u = 1.
double error_at_1s(const std::string& method, double h) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto integ = make_integrator(lag, SolverSettings{method, h});
  std::vector<double> x{0.0}, u{1.0};
  EXPECT_TRUE(integ->advance(0.0, 1.0, u, x).ok);
  return std::abs(x[0] - (1.0 - std::exp(-1.0 / 0.5)));
}

double observed_order(const std::string& method, double h) {
  return std::log2(error_at_1s(method, h) / error_at_1s(method, h / 2));
}

TEST(FixedStep, EulerConvergesWithOrderOne) {
  EXPECT_NEAR(observed_order("euler", 1e-3), 1.0, 0.05);
}

TEST(FixedStep, Rk4ConvergesWithOrderFour) {
  EXPECT_NEAR(observed_order("rk4", 2e-2), 4.0, 0.1);
}

TEST(FixedStep, CutsTheIntervalIntoEqualStepsNoLongerThanStep) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto integ = make_integrator(lag, SolverSettings{"rk4", 0.3e-3});
  std::vector<double> x{0.0}, u{1.0};
  integ->advance(0.0, 1e-3, u, x);
  EXPECT_EQ(integ->stats().steps, 4u);
  EXPECT_EQ(integ->stats().rhs_evaluations, 16u);
  EXPECT_DOUBLE_EQ(integ->stats().max_step_s, 0.25e-3);
  EXPECT_DOUBLE_EQ(integ->stats().min_step_s, 0.25e-3);
}

TEST(FixedStep, AStepThatDividesTheIntervalIsKept) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  auto integ = make_integrator(lag, SolverSettings{"euler", 50e-6});
  std::vector<double> x{0.0}, u{1.0};
  integ->advance(0.0, 500e-6, u, x);
  EXPECT_EQ(integ->stats().steps, 10u);
}

TEST(FixedStep, RejectsBadSettings) {
  models::FirstOrderLag lag("lag", 0.5, 0.0);
  EXPECT_THROW(make_integrator(lag, SolverSettings{"rk5", 1e-3}), std::invalid_argument);
  EXPECT_THROW(make_integrator(lag, SolverSettings{"rk4", 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace hilsim::solvers
