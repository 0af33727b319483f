#include "hilsim/models/engine/gas_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hilsim::models::engine {
namespace {

TEST(Orifice, ChokedFlowMatchesTheClosedForm) {
  // Psi at and below the critical ratio: sqrt(g (2/(g+1))^((g+1)/(g-1))), 0.6847 for air.
  const double g = 1.4;
  const Orifice o(g, 0.98);
  const double psi_choked = std::sqrt(g * std::pow(2.0 / (g + 1.0), (g + 1.0) / (g - 1.0)));
  EXPECT_NEAR(psi_choked, 0.6847, 1e-4);
  EXPECT_NEAR(o.pi_critical(), 0.5283, 1e-4);
  EXPECT_NEAR(o.psi(0.3), psi_choked, 1e-12);
  EXPECT_DOUBLE_EQ(o.psi(0.1), o.psi(o.pi_critical()));
  const double CdA = 1e-4, p = 2e5, T = 300.0, R = 287.0;
  EXPECT_NEAR(o.mass_flow(CdA, p, T, 0.5e5, T, R), CdA * p / std::sqrt(R * T) * psi_choked, 1e-12);
}

TEST(Orifice, FlowIsSignedAntisymmetricAndZeroAtEqualPressure) {
  const Orifice o(1.35, 0.98);
  const double a = o.mass_flow(1e-4, 1.2e5, 300.0, 1.0e5, 300.0, 287.0);
  EXPECT_GT(a, 0.0);
  EXPECT_DOUBLE_EQ(o.mass_flow(1e-4, 1.0e5, 300.0, 1.2e5, 300.0, 287.0), -a);
  EXPECT_EQ(o.mass_flow(1e-4, 1e5, 300.0, 1e5, 900.0, 287.0), 0.0);
}

TEST(Orifice, LinearisedNearOneIsContinuousWithAFiniteSlope) {
  const Orifice o(1.4, 0.98);
  EXPECT_NEAR(o.psi(0.98 - 1e-9), o.psi(0.98 + 1e-9), 1e-6);
  const double slope = (o.psi(0.999) - o.psi(0.9995)) / 0.0005;
  EXPECT_LT(slope, 100.0);  // the exact law's slope grows without bound
  EXPECT_NEAR(o.psi(0.99), 0.5 * o.psi(0.98), 1e-12);
}

TEST(Restriction, ContinuousAtTheLinearBandAndSigned) {
  const double H = 1.6e8, dp = 100.0;
  const double inside = restriction_flow(H, dp, 1e5 + dp - 1e-6, 300.0, 1e5, 300.0);
  const double outside = restriction_flow(H, dp, 1e5 + dp + 1e-6, 300.0, 1e5, 300.0);
  EXPECT_NEAR(inside, outside, 1e-9);
  EXPECT_NEAR(restriction_flow(H, dp, 1.05e5, 300.0, 1e5, 300.0), std::sqrt(1.05e5 * 5e3 / (H * 300.0)), 1e-12);
  EXPECT_DOUBLE_EQ(restriction_flow(H, dp, 1e5, 300.0, 1.05e5, 300.0),
                   -restriction_flow(H, dp, 1.05e5, 300.0, 1e5, 300.0));
}

TEST(WindowIndicator, PositiveExactlyInsideTheWindowIncludingAcross720) {
  constexpr double deg = std::numbers::pi / 180.0;
  EXPECT_GT(window_indicator(400 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_LT(window_indicator(300 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_LT(window_indicator(600 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_NEAR(window_indicator(350 * deg, 350 * deg, 590 * deg), 0.0, 1e-12);
  EXPECT_NEAR(window_indicator(590 * deg, 350 * deg, 590 * deg), 0.0, 1e-12);
  // Combustion from -13 to 37 CAD: inside at 715 and at 10, outside at 60.
  EXPECT_GT(window_indicator(715 * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_GT(window_indicator((720 + 10) * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_LT(window_indicator(60 * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_LT(window_indicator(0.0, 10 * deg, 10 * deg), 0.0);  // empty window
}

}  // namespace
}  // namespace hilsim::models::engine
