// One cylinder of a port-injected SI engine, single zone (docs/engine-model.md,
// "Cylinder"): fresh air, fuel vapour and burned gas masses and the internal
// energy of the charge; intake and exhaust valves (curtain area, cam-phased
// cosine lift, compressible orifice flow both ways); Wiebe combustion from
// spark plus ignition delay; Woschni wall heat transfer; port injection
// with an x-tau wall film and the port vapour carried in by the intake flow.
//
// The cylinder integrates its own crank angle from the engine speed input,
// so a held speed input still gives a smooth volume trace. What it exchanges
// with the manifolds, and its indicated torque, it also integrates from
// t = 0 (ports marked `integral`): across partitions the airpath receives
// exactly what left the cylinder.
#pragma once

#include <array>
#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/engine/gas_dynamics.hpp"
#include "hilsim/models/memo.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// Parameters shared by all cylinders; read from the `gas`, `fuel`,
// `geometry`, `valves`, `combustion`, `heat_transfer`, `injection` and
// `cylinder_init` sections of the engine parameter file.
// Parameters, in order: X(field, key, unit, min, max, source[, default]) (parameters.hpp);
// each valve's below its prefix.
#define HILSIM_CYLINDER_PARAMETERS(X)                                                                \
  X(lhv_J_kg, "fuel.lhv_J_kg", "J/kg", 1e7, 1e8, kGasDoc)                                             \
  X(afr_stoich, kAfrStoich)                                                                           \
  X(bore_m, "geometry.bore_m", "m", 0.01, 0.5, kKinematicsDoc)                                        \
  X(stroke_m, "geometry.stroke_m", "m", 0.01, 0.5, kKinematicsDoc)                                    \
  X(rod_m, "geometry.rod_m", "m", 0.02, 1.0, kKinematicsDoc)                                          \
  X(compression_ratio, "geometry.compression_ratio", "1", 4, 25, kKinematicsDoc)                      \
  X(p_crankcase_Pa, "geometry.p_crankcase_Pa", "Pa", 0, 1e6, kKinematicsDoc)                          \
  X(cd_zero_lift, "valves.cd_zero_lift", "1", 0.1, 1.0, kCylinderDoc)                                 \
  X(cd_slope_per_l_over_d, "valves.cd_slope_per_l_over_d", "1", -3, 0, kCylinderDoc)                  \
  X(psi_linear_above, kPsiLinearAbove)                                                                \
  X(wiebe_a, "combustion.wiebe_a", "1", 1, 10, kCombustionDoc)                                        \
  X(wiebe_m, "combustion.wiebe_m", "1", 0, 5, kCombustionDoc)                                         \
  X(burn_duration_deg, "combustion.burn_duration_deg", "deg", 10, 120, kCombustionDoc)                \
  X(ignition_delay_deg, "combustion.ignition_delay_deg", "deg", 0, 30, kCombustionDoc)                \
  X(combustion_efficiency, "combustion.efficiency", "1", 0.5, 1.0, kCombustionDoc)                    \
  X(woschni_c1_gas_exchange, "heat_transfer.woschni_c1_gas_exchange", "1", 0, 20, kHeatTransferDoc)   \
  X(woschni_c1_closed, "heat_transfer.woschni_c1_closed", "1", 0, 20, kHeatTransferDoc)               \
  X(woschni_c2_m_sK, "heat_transfer.woschni_c2_m_sK", "m/(s K)", 0, 0.1, kHeatTransferDoc)            \
  X(woschni_scale, "heat_transfer.woschni_scale", "1", 0, 5, kHeatTransferDoc, 1.0)                        \
  X(T_head_K, "heat_transfer.T_head_K", "K", 250, 1000, kHeatTransferDoc)                             \
  X(T_liner_K, "heat_transfer.T_liner_K", "K", 250, 1000, kHeatTransferDoc)                           \
  X(T_piston_K, "heat_transfer.T_piston_K", "K", 250, 1000, kHeatTransferDoc)                         \
  X(injector_flow_kg_s, "injection.injector_flow_kg_s", "kg/s", 1e-4, 0.1, kInjectionDoc)             \
  X(soi_deg, "injection.soi_deg", "deg", 0, 720, kInjectionDoc)                                       \
  X(film_fraction, "injection.film_fraction", "1", 0, 1, kInjectionDoc)                               \
  X(film_tau_s, "injection.film_tau_s", "s", 1e-3, 10, kInjectionDoc)                                 \
  X(port_volume_m3, "injection.port_volume_m3", "m3", 1e-6, 1e-2, kInjectionDoc)                      \
  X(peak_pressure_sample_deg, "combustion.peak_pressure_sample_deg", "deg", 0, 60, kCombustionDoc)    \
  X(init_p_Pa, "cylinder_init.p_Pa", "Pa", 1e4, 1e7, kCylinderDoc)                                    \
  X(init_T_K, "cylinder_init.T_K", "K", 200, 3000, kCylinderDoc)                                      \
  X(init_residual_fraction, "cylinder_init.residual_fraction", "1", 0, 1, kCylinderDoc)
#define HILSIM_VALVE_PARAMETERS(X)                                     \
  X(count, "count", "1", 1, 4, kCylinderDoc)                         \
  X(diameter_m, "diameter_m", "m", 0.005, 0.1, kCylinderDoc)         \
  X(lift_max_m, "lift_max_m", "m", 0.001, 0.03, kCylinderDoc)        \
  X(open_deg, "open_deg", "deg", 0, 720, kCylinderDoc)               \
  X(close_deg, "close_deg", "deg", 0, 720, kCylinderDoc)
struct CylinderParameters {
  Gas fresh, burned;                 // fresh charge (air + fuel vapour), burned gas
  double lhv_J_kg, afr_stoich;
  double bore_m, stroke_m, rod_m, compression_ratio, p_crankcase_Pa;
  struct Valve {  // under "valves.intake." and "valves.exhaust."
    int count;
    double diameter_m, lift_max_m, open_deg, close_deg;
    HILSIM_PARAMETERS(HILSIM_VALVE_PARAMETERS);
  } intake, exhaust;
  double cd_zero_lift, cd_slope_per_l_over_d, psi_linear_above;
  double wiebe_a, wiebe_m, burn_duration_deg, ignition_delay_deg, combustion_efficiency;
  double woschni_c1_gas_exchange, woschni_c1_closed, woschni_c2_m_sK, woschni_scale;
  double T_head_K, T_liner_K, T_piston_K;
  double injector_flow_kg_s, soi_deg, film_fraction, film_tau_s, port_volume_m3;
  double peak_pressure_sample_deg;
  double init_p_Pa, init_T_K, init_residual_fraction;
  HILSIM_PARAMETERS(HILSIM_CYLINDER_PARAMETERS);

  static CylinderParameters read(const ParameterSet& p);
  double displacement_m3() const;
};

// Ports, in order: X(index, name, unit[, integral[, nominal[, start]]]).
#define HILSIM_CYLINDER_INPUTS(X)                                                                 \
  X(p_im, "p_im", "Pa") X(T_im, "T_im", "K") X(p_em, "p_em", "Pa") X(T_em, "T_em", "K")           \
  X(F_em, "F_em", "1") X(omega, "omega", "rad/s") X(cam_in, "cam_in", "deg")                      \
  X(cam_ex, "cam_ex", "deg") X(spark_adv, "spark_adv", "deg") X(fuel_mass, "fuel_mass", "kg")       \
  /* fault inputs (docs/faults.md), healthy by default: the share of the charge that */ \
  /* does not burn (1: a misfire), the injector's flow against its rating (a clogged one) */     \
  X(misfire, "misfire", "1", "", 1.0, 0.0) X(injector_flow_fraction, "injector_flow_fraction", "1", "", 1.0, 1.0)
#define HILSIM_CYLINDER_STATES(X)                                                                 \
  X(theta, "theta", "rad", "", 10.0) X(m_air, "m_air", "kg", "", 5e-4)                            \
  X(m_fuel, "m_fuel", "kg", "", 3e-5) X(m_burned, "m_burned", "kg", "", 5e-4)                     \
  X(U, "U", "J", "", 200.0) X(m_film, "m_film", "kg", "", 2e-5)                                   \
  X(m_vapour, "m_vapour", "kg", "", 2e-5)                                                         \
  /* integrals since t = 0 */                                                                     \
  X(m_iv, "m_iv", "kg", "", 5e-4) X(H_iv, "H_iv", "J", "", 200.0)                                 \
  X(m_ev, "m_ev", "kg", "", 5e-4) X(H_ev, "H_ev", "J", "", 500.0)                                 \
  X(F_ev, "F_ev", "kg", "", 3e-5) X(J_ind, "J_ind", "N m s", "", 1.0)                             \
  X(m_inj, "m_inj", "kg", "", 3e-5)                                                               \
  /* work and burned fuel, with their samples at BDC and the cycle figures (held) */              \
  X(W, "W", "J", "", 200.0) X(W_bdc, "W_bdc", "J", "", 200.0, {}, kHeld)                           \
  X(m_fb, "m_fb", "kg", "", 3e-5) X(m_fb_bdc, "m_fb_bdc", "kg", "", 3e-5, {}, kHeld)               \
  X(imep_net, "imep_net", "Pa", "", 1e6, {}, kHeld) X(imep_gross, "imep_gross", "Pa", "", 1e6, {}, kHeld) \
  X(eta_ig, "eta_ig", "1", "", 0.4, {}, kHeld)                                                     \
  /* held at IVC */                                                                               \
  X(p_ivc, "p_ivc", "Pa", "", 1e5, {}, kHeld) X(V_ivc, "V_ivc", "m3", "", 5e-4, {}, kHeld)         \
  X(T_ivc, "T_ivc", "K", "", 300.0, {}, kHeld) X(lambda_trapped, "lambda_trapped", "1", "", 1.0, {}, kHeld) \
  X(m_trapped, "m_trapped", "kg", "", 5e-4, {}, kHeld)                                             \
  /* held at the peak-pressure angle */                                                           \
  X(p_peak, "p_peak", "Pa", "", 5e6, {}, kHeld)
#define HILSIM_CYLINDER_OUTPUTS(X)                                                                \
  X(y_p, "p", "Pa") X(y_T, "T", "K") X(y_V, "V", "m3") X(y_theta_deg, "theta_deg", "deg")         \
  X(y_x_burned, "x_burned", "1")                                                                  \
  X(y_mdot_iv, "mdot_iv", "kg/s", "m_iv") X(y_m_iv, "m_iv", "kg")                                 \
  X(y_Hdot_iv, "Hdot_iv", "W", "H_iv") X(y_H_iv, "H_iv", "J")                                     \
  X(y_mdot_ev, "mdot_ev", "kg/s", "m_ev") X(y_m_ev, "m_ev", "kg")                                 \
  X(y_Hdot_ev, "Hdot_ev", "W", "H_ev") X(y_H_ev, "H_ev", "J")                                     \
  X(y_Fdot_ev, "Fdot_ev", "kg/s", "F_ev") X(y_F_ev, "F_ev", "kg")                                 \
  X(y_tau_ind, "tau_ind", "N m", "J_ind") X(y_J_ind, "J_ind", "N m s")                            \
  X(y_imep_net, "imep_net", "Pa", "", 1.0, {}, kHeld)                                             \
  X(y_imep_gross, "imep_gross", "Pa", "", 1.0, {}, kHeld) X(y_eta_ig, "eta_ig", "1", "", 1.0, {}, kHeld) \
  X(y_lambda_trapped, "lambda_trapped", "1", "", 1.0, {}, kHeld)                                   \
  X(y_m_trapped, "m_trapped", "kg", "", 1.0, {}, kHeld) X(y_p_peak, "p_peak", "Pa", "", 1.0, {}, kHeld) \
  X(y_m_total, "m_total", "kg") X(y_m_injected, "m_injected", "kg")

class Cylinder final : public Component {
 public:
  HILSIM_PORTS(In, n_in, kInputs, HILSIM_CYLINDER_INPUTS);
  HILSIM_PORTS(X, n_x, kStates, HILSIM_CYLINDER_STATES);
  HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_CYLINDER_OUTPUTS);
  // Event indicators, one per window: each rises at the first event named
  // and falls at the second.
  enum G : std::size_t {
    intake_open,         // IVO .. IVC
    exhaust_open,        // EVO .. EVC
    combustion,          // SOC (spark + ignition delay) .. EOC
    injection,           // SOI .. EOI
    power_stroke,        // firing TDC .. BDC (expansion)
    compression_stroke,  // BDC (compression) .. firing TDC
    after_peak,          // peak-pressure sample angle .. EVO
    n_g
  };

  // `phase_deg`: where this cylinder's firing TDC lies on the crankshaft's
  // 720-degree cycle (0, 180, 360, 540 in firing order).
  Cylinder(std::string name, const CylinderParameters& params, double phase_deg, double theta0_crank_deg);

  bool has_direct_feedthrough() const override { return true; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;
  void outputs_and_derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                               std::span<double> y, std::span<double> dx) const override;
  void event_indicators(double t_s, std::span<const double> x, std::span<const double> u,
                        std::span<double> g) const override;
  void discrete_update(double t_s, std::span<double> x, std::span<const double> u,
                       std::span<const Crossing> crossed) const override;
  EventKind event_kind(std::size_t indicator, Crossing direction) const override;

  double volume_m3(double theta_rad) const;

 private:
  struct Kinematics {
    double V_m3, dV_dtheta_m3;
  };
  // The volume and its slope at theta from one sine, cosine and root.
  Kinematics kinematics(double theta_rad) const;
  // Everything derivatives() and outputs() both need, from one evaluation.
  struct Flows {
    double m, cv, T, p, V, dV_dtheta, theta_mod;
    double y_air, y_fuel, y_burned;          // mass fractions of the charge
    double mdot_iv, Hdot_iv;                 // intake manifold side: + into the cylinder
    double mdot_ev, Hdot_ev, Fdot_ev;        // exhaust manifold side: + out of the cylinder
    double dm_air, dm_fuel, dm_burned, dH;   // what the valves do to the charge
    double vapour_in, fuel_backflow;         // port vapour carried in / fuel pushed back
    double tau_ind;
  };
  // The two halves of the model, from one evaluation of the flows.
  void rates(const Flows& f, std::span<const double> x, std::span<const double> u, std::span<double> dx) const;
  void signals(const Flows& f, std::span<const double> x, std::span<double> y) const;
  // The flows at (x, u), evaluated once per point (memo.hpp): a solver asks
  // for the event indicators' inputs at the end of a step (the outputs
  // through a Diagram), then for the next stage's derivatives there.
  const Flows& flows(std::span<const double> x, std::span<const double> u) const;
  Flows evaluate(std::span<const double> x, std::span<const double> u) const;
  double valve_lift_m(const CylinderParameters::Valve& v, double theta_mod_rad, double shift_deg) const;
  double soc_deg(std::span<const double> u) const;
  double injection_duration_rad(std::span<const double> u) const;

  CylinderParameters p_;
  double theta0_rad_;
  double piston_area_m2_, crank_radius_m_, V_clearance_m3_, V_displaced_m3_;
  double woschni_h_scale_;  // scale 3.26 B^-0.2 of Woschni's correlation: constant
  Orifice intake_orifice_, exhaust_orifice_;
  mutable Memo<Flows, std::size_t{n_x} + std::size_t{n_in}> flows_;
  mutable std::array<CycleWindow, n_g> windows_;  // one per event indicator
};

}  // namespace hilsim::models::engine
