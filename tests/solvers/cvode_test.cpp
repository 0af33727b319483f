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
