// Flow and gas relations shared by the cylinder and the airpath: ideal gas
// properties, the compressible orifice (valves, throttle, wastegate) and the
// incompressible restriction (air filter, charge-air cooler, exhaust).
// Pure, inline functions: they run in every RHS evaluation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hilsim/models/engine/engine_parameters.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// A calorically perfect gas.
struct Gas {
  double R_J_kgK = 287.0;
  double gamma = 1.4;
  double cv_J_kgK() const { return R_J_kgK / (gamma - 1.0); }
  double cp_J_kgK() const { return gamma * R_J_kgK / (gamma - 1.0); }
};

// The engine's two gases, from the `gas` section: fresh charge (air, with
// fuel vapour in the cylinder) and burned gas, with one gas constant.
#define HILSIM_GAS_PARAMETERS(X)                                                     \
  X(R_J_kgK, "gas.R_J_kgK", "J/(kg K)", 200, 400, kGasDoc)                           \
  X(gamma_fresh, "gas.gamma_fresh", "1", 1.1, 1.67, kGasDoc)                         \
  X(gamma_burned, "gas.gamma_burned", "1", 1.1, 1.67, kGasDoc)
struct Gases {
  double R_J_kgK, gamma_fresh, gamma_burned;
  HILSIM_PARAMETERS(HILSIM_GAS_PARAMETERS);
  Gas fresh() const { return {R_J_kgK, gamma_fresh}; }
  Gas burned() const { return {R_J_kgK, gamma_burned}; }
};
inline Gases read_gases(const ParameterSet& p) {
  Gases g;
  g.read_declared(p);
  return g;
}

// Compressible flow through an orifice (Heywood, ICE Fundamentals, app. C):
//   mdot = CdA p_up / sqrt(R T_up) Psi(Pi),  Pi = p_down / p_up,
//   Psi = sqrt(2g/(g-1) (Pi^(2/g) - Pi^((g+1)/g))), Pi clipped at the
// critical ratio (2/(g+1))^(g/(g-1)). dPsi/dPi is infinite at Pi -> 1, so
// above Pi_linear Psi is the straight line to Psi(1) = 0: a fixed-step
// solver would ring on the singular slope.
class Orifice {
 public:
  Orifice() = default;
  Orifice(double gamma, double pi_linear) : gamma_(gamma), pi_linear_(pi_linear) {
    pi_crit_ = std::pow(2.0 / (gamma + 1.0), gamma / (gamma - 1.0));
    psi_crit_ = psi_exact(pi_crit_);
    psi_linear_ = psi_exact(pi_linear_);
  }

  double gamma() const { return gamma_; }
  double pi_critical() const { return pi_crit_; }

  double psi(double pi) const {
    if (pi <= pi_crit_) return psi_crit_;
    if (pi >= pi_linear_) return psi_linear_ * (1.0 - pi) / (1.0 - pi_linear_);
    return psi_exact(pi);
  }

  // Signed mass flow from side a to side b [kg/s]; negative when b is
  // upstream. Each side's gas temperature is its own.
  double mass_flow(double CdA_m2, double p_a_Pa, double T_a_K, double p_b_Pa, double T_b_K,
                   double R_J_kgK) const {
    if (p_a_Pa >= p_b_Pa)
      return CdA_m2 * p_a_Pa / std::sqrt(R_J_kgK * T_a_K) * psi(p_b_Pa / p_a_Pa);
    return -CdA_m2 * p_b_Pa / std::sqrt(R_J_kgK * T_b_K) * psi(p_a_Pa / p_b_Pa);
  }

 private:
  double psi_exact(double pi) const {
    // Pi^((g+1)/g) = Pi^(1/g) * Pi: one pow instead of two.
    const double a = std::pow(pi, 1.0 / gamma_);
    return std::sqrt(std::max(0.0, 2.0 * gamma_ / (gamma_ - 1.0) * (a * a - a * pi)));
  }

  double gamma_ = 1.4, pi_linear_ = 0.98, pi_crit_ = 0.5, psi_crit_ = 0.0, psi_linear_ = 0.0;
};

// Incompressible restriction (Eriksson & Nielsen 2014, eq. 7.8):
//   mdot = sqrt(p_up dp / (H T_up)), linear below dp_linear so that the
// slope stays finite at dp = 0. Signed, positive from a to b.
inline double restriction_flow(double H, double dp_linear_Pa, double p_a_Pa, double T_a_K,
                               double p_b_Pa, double T_b_K) {
  const double dp = p_a_Pa - p_b_Pa;
  const double p_up = dp >= 0.0 ? p_a_Pa : p_b_Pa;
  const double T_up = dp >= 0.0 ? T_a_K : T_b_K;
  const double adp = std::abs(dp);
  const double mdot = adp >= dp_linear_Pa ? std::sqrt(p_up * adp / (H * T_up))
                                          : std::sqrt(p_up / (H * T_up * dp_linear_Pa)) * adp;
  return dp >= 0.0 ? mdot : -mdot;
}

// Temperature derivative of a well-mixed adiabatic volume of mass m at T,
// from its net mass flow dm and net enthalpy flow dH (inflows at their own
// temperature, outflows at T): d(m cv T)/dt = dH  =>  dT = (dH - cv T dm)/(m cv).
inline double volume_dT(double m_kg, double T_K, double dm_kg_s, double dH_W, double cv_J_kgK) {
  return (dH_W - cv_J_kgK * T_K * dm_kg_s) / (m_kg * cv_J_kgK);
}

// First-order actuator towards a setpoint clipped to its range.
inline double actuator_rate(double position, double command, double lo, double hi, double tau_s) {
  return (std::clamp(command, lo, hi) - position) / tau_s;
}

inline constexpr double kCycle_rad = 4.0 * std::numbers::pi;  // one four-stroke cycle, 720 CAD

// A crank angle on its 4*pi (720 CAD) cycle, in [0, 4 pi).
inline double cycle_angle(double theta_rad) {
  const double a = std::fmod(theta_rad, kCycle_rad);
  return a < 0.0 ? a + kCycle_rad : a;
}

// A crank angle's half angle, its cosine and sine taken once for every
// window that tests it.
struct HalfAngle {
  explicit HalfAngle(double theta_rad) : cos(std::cos(0.5 * theta_rad)), sin(std::sin(0.5 * theta_rad)) {}
  double cos, sin;
};

// An event indicator for a window [open, close] of the 4*pi (720 CAD)
// cycle: cos((theta - centre)/2) - cos(half_width/2) is positive exactly
// inside the window, so it rises through zero at `open` and falls at
// `close`, once each per cycle, smooth and with no wrap-around jump. (Any
// periodic indicator crosses zero twice per cycle; pairing the two crossings
// with two real events leaves no spurious ones.) As
// cos(theta/2) cos(centre/2) + sin(theta/2) sin(centre/2) - cos(half_width/2),
// the window's own cosines are taken again only when it moves (with a cam,
// the spark, the injection's length); it differs from the direct form by
// rounding only (tests/models/gas_dynamics_test.cpp: below 1e-15).
class CycleWindow {
 public:
  double indicator(const HalfAngle& a, double open_rad, double close_rad) {
    if (!(close_rad > open_rad)) return -1.0;  // an empty window never opens
    if (open_rad != open_ || close_rad != close_) {
      const double half_centre = 0.25 * (open_rad + close_rad);
      open_ = open_rad, close_ = close_rad;
      cos_c_ = std::cos(half_centre), sin_c_ = std::sin(half_centre);
      cos_hw_ = std::cos(0.25 * (close_rad - open_rad));
    }
    return a.cos * cos_c_ + a.sin * sin_c_ - cos_hw_;
  }

 private:
  double open_ = std::numeric_limits<double>::quiet_NaN(), close_ = open_;
  double cos_c_ = 0.0, sin_c_ = 0.0, cos_hw_ = 0.0;
};

}  // namespace hilsim::models::engine
