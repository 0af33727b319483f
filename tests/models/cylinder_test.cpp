// One cylinder alone, valves closed: the kinematics, the first law and the
// Wiebe burn against their closed forms.
#include "hilsim/models/engine/cylinder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine_test_cell.hpp"
#include "hilsim/config/run_config.hpp"
#include "hilsim/solvers/integrator.hpp"

namespace hilsim::models::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

CylinderParameters parameters(bool adiabatic) {
  ParameterSet p = config::load_parameters(testing::source_path("configs/params/engine.yaml"));
  if (adiabatic) p.set("heat_transfer.woschni_scale", 0.0, "test", "1");
  return CylinderParameters::read(p);
}

struct ClosedCylinder {
  CylinderParameters params;
  Cylinder cyl;
  std::vector<double> x, u, y;

  ClosedCylinder(bool adiabatic, double theta_deg, double fuel_air_ratio)
      : params(parameters(adiabatic)), cyl("c", params, 0.0, 0.0),
        x(cyl.num_states()), u(Cylinder::n_in, 0.0), y(cyl.num_outputs()) {
    cyl.initial_state(x);
    x[Cylinder::theta] = theta_deg * kDeg;
    const double V = cyl.volume_m3(x[Cylinder::theta]), p = 1.5e5, T = 350.0;
    const double m = p * V / (params.fresh.R_J_kgK * T);
    x[Cylinder::m_burned] = 0.0;
    x[Cylinder::m_fuel] = m * fuel_air_ratio / (1.0 + fuel_air_ratio);
    x[Cylinder::m_air] = m - x[Cylinder::m_fuel];
    x[Cylinder::U] = m * params.fresh.cv_J_kgK() * T;
    u[Cylinder::p_im] = u[Cylinder::p_em] = 1e5;
    u[Cylinder::T_im] = 300.0;
    u[Cylinder::T_em] = 900.0;
    u[Cylinder::omega] = 2500.0 * std::numbers::pi / 30.0;
    u[Cylinder::spark_adv] = 20.0;
  }
  void run_to(double theta_deg) {
    auto integ = solvers::make_integrator(cyl, {"rk4", 1e-6});
    const double dt = (theta_deg * kDeg - x[Cylinder::theta]) / u[Cylinder::omega];
    ASSERT_TRUE(integ->advance(0.0, dt, u, x).ok);
  }
  double out(Cylinder::Y i) {
    cyl.outputs(0.0, x, u, y);
    return y[i];
  }
};

TEST(Cylinder, VolumeSpansClearanceToClearancePlusDisplacement) {
  const CylinderParameters p = parameters(false);
  const Cylinder c("c", p, 0.0, 0.0);
  const double Vd = p.displacement_m3();
  EXPECT_NEAR(Vd * 4, 1.998e-3, 1e-5);  // 1998 cc
  EXPECT_NEAR(c.volume_m3(0.0), Vd / (p.compression_ratio - 1.0), 1e-12);
  EXPECT_NEAR(c.volume_m3(std::numbers::pi), Vd * p.compression_ratio / (p.compression_ratio - 1.0), 1e-12);
}

TEST(Cylinder, AdiabaticClosedCompressionKeepsPVGammaConstant) {
  ClosedCylinder c(true, 600.0, 0.0);  // after IVC, no fuel
  const double gamma = c.params.fresh.gamma;
  const double before = c.out(Cylinder::y_p) * std::pow(c.out(Cylinder::y_V), gamma);
  const double U0 = c.x[Cylinder::U], W0 = c.x[Cylinder::W];
  c.run_to(710.0);
  const double after = c.out(Cylinder::y_p) * std::pow(c.out(Cylinder::y_V), gamma);
  EXPECT_NEAR(after / before, 1.0, 1e-9);
  // First law with no heat and no flow: dU = -p dV.
  EXPECT_NEAR(c.x[Cylinder::U] - U0, -(c.x[Cylinder::W] - W0), 1e-9 * U0);
}

TEST(Cylinder, WiebeBurnsOneMinusExpMinusAOfTheFuelAndReleasesItsHeat) {
  ClosedCylinder c(true, 700.0, 1.0 / 14.6);  // stoichiometric, before the spark (-20 CAD)
  const double fuel0 = c.x[Cylinder::m_fuel], U0 = c.x[Cylinder::U], W0 = c.x[Cylinder::W];
  c.run_to(720.0 + 100.0);  // combustion ends at -13 + 50 = 37 CAD
  const double burned = c.x[Cylinder::m_fb];
  EXPECT_NEAR(burned / fuel0, 1.0 - std::exp(-c.params.wiebe_a), 1e-6);
  EXPECT_NEAR(c.x[Cylinder::m_fuel], fuel0 - burned, 1e-12);
  const double heat = c.params.combustion_efficiency * c.params.lhv_J_kg * burned;
  EXPECT_NEAR(c.x[Cylinder::U] - U0, heat - (c.x[Cylinder::W] - W0), 1e-8 * heat);
  // Gross work from a closed adiabatic cycle piece: the charge expanded.
  EXPECT_GT(c.x[Cylinder::W] - W0, 0.0);
}

TEST(Cylinder, WallHeatTransferCoolsAHotChargeTowardsTheWalls) {
  ClosedCylinder hot(false, 600.0, 0.0), adiabatic(true, 600.0, 0.0);
  hot.run_to(710.0);
  adiabatic.run_to(710.0);
  EXPECT_LT(hot.out(Cylinder::y_T), adiabatic.out(Cylinder::y_T));
  EXPECT_GT(hot.out(Cylinder::y_T), 0.9 * adiabatic.out(Cylinder::y_T));  // Woschni: a few percent
}

}  // namespace
}  // namespace hilsim::models::engine
