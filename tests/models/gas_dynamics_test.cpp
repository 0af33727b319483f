#include "hilsim/models/engine/gas_dynamics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// The indicator as the direct formula defines it, cos((theta - centre)/2) - cos(half_width/2).
double direct_window(double theta, double open, double close) {
  return std::cos(0.5 * (theta - 0.5 * (open + close))) - std::cos(0.25 * (close - open));
}

TEST(WindowIndicator, PositiveExactlyInsideTheWindowIncludingAcross720) {
  constexpr double deg = std::numbers::pi / 180.0;
  CycleWindow w;
  auto g = [&](double theta, double open, double close) { return w.indicator(HalfAngle(theta), open, close); };
  EXPECT_GT(g(400 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_LT(g(300 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_LT(g(600 * deg, 350 * deg, 590 * deg), 0.0);
  EXPECT_NEAR(g(350 * deg, 350 * deg, 590 * deg), 0.0, 1e-12);
  EXPECT_NEAR(g(590 * deg, 350 * deg, 590 * deg), 0.0, 1e-12);
  // Combustion from -13 to 37 CAD: inside at 715 and at 10, outside at 60.
  EXPECT_GT(g(715 * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_GT(g((720 + 10) * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_LT(g(60 * deg, -13 * deg, 37 * deg), 0.0);
  EXPECT_LT(g(0.0, 10 * deg, 10 * deg), 0.0);  // empty window
}

// Over the angles a run reaches (theta grows without wrapping: 20 s at
// 6000 rpm is 12 600 rad) and windows moving as the cams, the spark and the
// injection do, the cached form is the direct one to rounding: the direct
// form rounds theta - centre (half an ulp of theta), the cached one only
// its products (a few 1e-16).
TEST(WindowIndicator, TheCachedFormIsTheDirectOneToRounding) {
  constexpr double deg = std::numbers::pi / 180.0;
  CycleWindow w;
  double worst = 0.0, worst_bound = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double theta = 12600.0 * i / 200000.0;
    const double open = (340.0 + 30.0 * std::sin(0.001 * i)) * deg, close = open + (10.0 + 230.0 * (i % 7) / 6.0) * deg;
    const double diff = std::abs(w.indicator(HalfAngle(theta), open, close) - direct_window(theta, open, close));
    const double bound = 0.5 * (std::nextafter(theta, 1e9) - theta) + 1e-15;
    worst = std::max(worst, diff);
    worst_bound = std::max(worst_bound, diff / bound);
    EXPECT_LE(diff, bound) << "theta " << theta;
  }
  std::printf("window indicator, cached against direct: largest difference %.3g (%.2f of the bound)\n", worst,
              worst_bound);
}

}  // namespace
}  // namespace hilsim::models::engine
