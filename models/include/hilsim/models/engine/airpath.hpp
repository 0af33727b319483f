// The gas path around the cylinders (docs/engine-model.md, "Airpath"): air
// filter, compressor (map model), charge-air cooler, throttle, intake
// manifold, exhaust manifold, turbine and wastegate, turbine outlet and
// exhaust system, the turbo shaft, and first-order actuators for throttle,
// wastegate and both cam phasers. Filling-and-emptying volumes; every
// output depends on the state only (no direct feedthrough).
//
// The cylinders' exchange with the manifolds comes in as rates (mass,
// enthalpy and fuel-equivalent mass per cylinder); the airpath also
// integrates what it absorbed and what crossed its ambient boundaries, so a
// mass balance over the whole engine can be closed exactly.
#pragma once

#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/engine/gas_dynamics.hpp"
#include "hilsim/models/memo.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// Parameters, in order: X(field, key, unit, min, max, source[, default]) (parameters.hpp).
#define HILSIM_AIRPATH_PARAMETERS(X)                                                       \
  X(afr_stoich, kAfrStoich)                                                                 \
  X(p_ambient_Pa, "ambient.p_Pa", "Pa", 5e4, 1.2e5, kAirpathDoc)                            \
  X(T_ambient_K, "ambient.T_K", "K", 220, 330, kAirpathDoc)                                 \
  X(V_air_filter_m3, "volumes.air_filter_m3", "m3", 1e-4, 0.1, kAirpathDoc)                 \
  X(V_compressor_out_m3, "volumes.compressor_out_m3", "m3", 1e-4, 0.1, kAirpathDoc)         \
  X(V_cooler_m3, "volumes.cooler_m3", "m3", 1e-4, 0.1, kAirpathDoc)                         \
  X(V_intake_m3, "volumes.intake_manifold_m3", "m3", 1e-4, 0.1, kAirpathDoc)                \
  X(V_exhaust_m3, "volumes.exhaust_manifold_m3", "m3", 1e-4, 0.1, kAirpathDoc)              \
  X(V_turbine_out_m3, "volumes.turbine_out_m3", "m3", 1e-4, 0.1, kAirpathDoc)               \
  X(H_air_filter, "restrictions.H_air_filter", "1/m4", 1e5, 1e11, kAirpathDoc)              \
  X(H_cooler, "restrictions.H_cooler", "1/m4", 1e5, 1e11, kAirpathDoc)                      \
  X(H_exhaust, "restrictions.H_exhaust", "1/m4", 1e5, 1e11, kAirpathDoc)                    \
  X(restriction_dp_linear_Pa, "restrictions.dp_linear_Pa", "Pa", 1, 1e4, kAirpathDoc)       \
  X(throttle_a0_m2, "throttle.a0_m2", "m2", -1, 1, kAirpathDoc)                             \
  X(throttle_a1_m2, "throttle.a1_m2", "m2", -1, 1, kAirpathDoc)                             \
  X(throttle_a2_m2, "throttle.a2_m2", "m2", -1, 1, kAirpathDoc)                             \
  X(throttle_deg_per_pct, "throttle.deg_per_pct", "deg", 0.1, 2, kAirpathDoc)               \
  X(throttle_closed_deg, "throttle.closed_deg", "deg", 0, 20, kAirpathDoc)                  \
  X(throttle_gamma, "throttle.gamma", "1", 1.1, 3, kAirpathDoc)                             \
  X(throttle_tau_s, "throttle.tau_s", "s", 1e-3, 10, kAirpathDoc)                           \
  X(psi_linear_above, kPsiLinearAbove)                                                      \
  X(compressor_D_m, "compressor.diameter_m", "m", 0.01, 0.2, kAirpathDoc)                   \
  X(compressor_K1, "compressor.K1", "1", 0, 10, kAirpathDoc)                                \
  X(compressor_K2, "compressor.K2", "1", 1, 100, kAirpathDoc)                               \
  X(compressor_eta_max, "compressor.eta_max", "1", 0.3, 1, kAirpathDoc)                     \
  X(compressor_mdot_corr_opt, "compressor.mdot_corr_opt_kg_s", "kg/s", 0, 1, kAirpathDoc)   \
  X(compressor_pi_opt_term, "compressor.pi_opt_term", "1", 1, 5, kAirpathDoc)               \
  X(compressor_Q11, "compressor.Q11", "1", 0, 1000, kAirpathDoc)                            \
  X(compressor_Q12, "compressor.Q12", "1", -1000, 1000, kAirpathDoc)                        \
  X(compressor_Q22, "compressor.Q22", "1", 0, 1000, kAirpathDoc)                            \
  X(compressor_eta_min, "compressor.eta_min", "1", 0.05, 1, kAirpathDoc)                    \
  X(compressor_gamma, "compressor.gamma", "1", 1.1, 1.67, kAirpathDoc)                      \
  X(compressor_T_ref_K, "compressor.T_ref_K", "K", 200, 400, kAirpathDoc)                   \
  X(compressor_p_ref_Pa, "compressor.p_ref_Pa", "Pa", 5e4, 2e5, kAirpathDoc)                \
  X(compressor_H_windmill, "compressor.H_windmill", "1/m4", 1e5, 1e11, kAirpathDoc)         \
  X(cooler_effectiveness, "cooler.effectiveness", "1", 0, 1, kAirpathDoc)                   \
  X(T_coolant_K, "cooler.T_coolant_K", "K", 250, 400, kAirpathDoc)                          \
  X(turbine_k1, "turbine.k1", "kg K^0.5/(s kPa)", 1e-4, 1, kAirpathDoc)                     \
  X(turbine_k2, "turbine.k2", "1", 0.5, 5, kAirpathDoc)                                     \
  X(turbine_eta_max, "turbine.eta_max", "1", 0.1, 1, kAirpathDoc)                           \
  X(turbine_bsr_opt, "turbine.bsr_opt", "1", 0.1, 1, kAirpathDoc)                           \
  X(turbine_D_m, "turbine.diameter_m", "m", 0.01, 0.2, kAirpathDoc)                         \
  X(turbine_pi_linear_above, "turbine.pi_linear_above", "1", 0.9, 0.9999, kAirpathDoc)      \
  X(wastegate_A_max_m2, "wastegate.A_max_m2", "m2", 0, 0.01, kAirpathDoc)                   \
  X(wastegate_cd, "wastegate.cd", "1", 0.1, 1, kAirpathDoc)                                 \
  X(wastegate_tau_s, "wastegate.tau_s", "s", 1e-3, 10, kAirpathDoc)                         \
  X(turbo_inertia_kgm2, "turbo.inertia_kgm2", "kg m2", 1e-6, 1e-2, kAirpathDoc)             \
  X(turbo_friction_Nms, "turbo.friction_Nms", "N m s", 0, 1e-3, kAirpathDoc)                \
  X(turbo_omega_min_rad_s, "turbo.omega_min_rad_s", "rad/s", 1, 1e4, kAirpathDoc)           \
  X(turbo_omega0_rad_s, "turbo.omega0_rad_s", "rad/s", 1, 3e4, kAirpathDoc)                 \
  X(cam_in_max_deg, "cams.intake_max_advance_deg", "deg", 0, 90, kAirpathDoc)               \
  X(cam_ex_max_deg, "cams.exhaust_max_retard_deg", "deg", 0, 90, kAirpathDoc)               \
  X(cam_tau_s, "cams.tau_s", "s", 1e-3, 10, kAirpathDoc)                                    \
  X(init_T_exhaust_K, kInitialExhaustTemperature)
struct AirpathParameters {
  Gas air, exhaust;
  double afr_stoich;
  double p_ambient_Pa, T_ambient_K;
  double V_air_filter_m3, V_compressor_out_m3, V_cooler_m3, V_intake_m3, V_exhaust_m3, V_turbine_out_m3;
  double H_air_filter, H_cooler, H_exhaust, restriction_dp_linear_Pa;
  double throttle_a0_m2, throttle_a1_m2, throttle_a2_m2, throttle_deg_per_pct, throttle_closed_deg,
      throttle_gamma, throttle_tau_s;
  double psi_linear_above;
  double compressor_D_m, compressor_K1, compressor_K2, compressor_eta_max, compressor_mdot_corr_opt,
      compressor_pi_opt_term, compressor_Q11, compressor_Q12, compressor_Q22, compressor_eta_min,
      compressor_gamma, compressor_T_ref_K, compressor_p_ref_Pa, compressor_H_windmill;
  double cooler_effectiveness, T_coolant_K;
  double turbine_k1, turbine_k2, turbine_eta_max, turbine_bsr_opt, turbine_D_m, turbine_pi_linear_above;
  double wastegate_A_max_m2, wastegate_cd, wastegate_tau_s;
  double turbo_inertia_kgm2, turbo_friction_Nms, turbo_omega_min_rad_s, turbo_omega0_rad_s;
  double cam_in_max_deg, cam_ex_max_deg, cam_tau_s;
  double init_T_exhaust_K;
  HILSIM_PARAMETERS(HILSIM_AIRPATH_PARAMETERS);

  static AirpathParameters read(const ParameterSet& p);
};

// Ports, in order: X(index, name, unit[, integral[, nominal[, start]]]).
#define HILSIM_AIRPATH_INPUTS(X)                                                                  \
  X(throttle_cmd, "throttle_cmd", "%") X(wastegate_cmd, "wastegate_cmd", "1")                     \
  X(cam_in_cmd, "cam_in_cmd", "deg") X(cam_ex_cmd, "cam_ex_cmd", "deg")                           \
  /* a fault input (docs/faults.md): a leak from the charge-air cooler to ambient */     \
  X(boost_leak_area, "boost_leak_area", "m2", "", 1.0, 0.0)
#define HILSIM_AIRPATH_CYLINDER_INPUTS(X)                                                         \
  X(mdot_iv, "mdot_iv", "kg/s") X(Hdot_iv, "Hdot_iv", "W") X(mdot_ev, "mdot_ev", "kg/s")          \
  X(Hdot_ev, "Hdot_ev", "W") X(Fdot_ev, "Fdot_ev", "kg/s")
#define HILSIM_AIRPATH_STATES(X)                                                                  \
  X(m_af, "m_af", "kg", "", 0.015) X(m_c, "m_c", "kg", "", 0.008) X(T_c, "T_c", "K", "", 350.0)   \
  X(m_ic, "m_ic", "kg", "", 0.006) X(T_ic, "T_ic", "K", "", 320.0)                                \
  X(m_im, "m_im", "kg", "", 0.002) X(T_im, "T_im", "K", "", 320.0)                                \
  X(m_em, "m_em", "kg", "", 0.001) X(T_em, "T_em", "K", "", 1000.0) X(F_em, "F_em", "kg", "", 6e-5) \
  X(m_t, "m_t", "kg", "", 0.02) X(T_t, "T_t", "K", "", 900.0)                                     \
  X(omega_tc, "omega_tc", "rad/s", "", 1e4)                                                       \
  X(throttle, "throttle", "%", "", 10.0) X(wastegate, "wastegate", "1", "", 1.0)                  \
  X(cam_in, "cam_in", "deg", "", 10.0) X(cam_ex, "cam_ex", "deg", "", 10.0)                       \
  X(m_from_ambient, "m_from_ambient", "kg", "", 0.01) X(m_to_ambient, "m_to_ambient", "kg", "", 0.01) \
  X(m_iv_absorbed, "m_iv_absorbed", "kg", "", 0.01) X(m_ev_absorbed, "m_ev_absorbed", "kg", "", 0.01)
#define HILSIM_AIRPATH_OUTPUTS(X)                                                                 \
  X(y_p_af, "p_af", "Pa") X(y_p_c, "p_c", "Pa") X(y_T_c, "T_c", "K")                              \
  X(y_p_boost, "p_boost", "Pa") X(y_T_boost, "T_boost", "K")                                      \
  X(y_p_im, "p_im", "Pa") X(y_T_im, "T_im", "K") X(y_p_em, "p_em", "Pa") X(y_T_em, "T_em", "K")   \
  X(y_F_em, "F_em", "1") X(y_lambda_em, "lambda_em", "1") X(y_p_t, "p_t", "Pa") X(y_T_t, "T_t", "K") \
  X(y_omega_tc, "omega_tc", "rad/s")                                                              \
  X(y_mdot_c, "mdot_c", "kg/s") X(y_mdot_th, "mdot_th", "kg/s") X(y_mdot_t, "mdot_t", "kg/s")     \
  X(y_mdot_wg, "mdot_wg", "kg/s")                                                                 \
  X(y_throttle, "throttle", "%") X(y_wastegate, "wastegate", "1")                                 \
  X(y_cam_in, "cam_in", "deg") X(y_cam_ex, "cam_ex", "deg")                                       \
  X(y_eta_c, "eta_c", "1") X(y_pi_c, "pi_c", "1") X(y_P_c, "P_c", "W") X(y_P_t, "P_t", "W")       \
  X(y_m_total, "m_total", "kg") X(y_m_from_ambient, "m_from_ambient", "kg")                       \
  X(y_m_to_ambient, "m_to_ambient", "kg") X(y_m_iv_absorbed, "m_iv_absorbed", "kg")               \
  X(y_m_ev_absorbed, "m_ev_absorbed", "kg")

class Airpath final : public Component {
 public:
  HILSIM_PORTS(In, n_fixed_in, kInputs, HILSIM_AIRPATH_INPUTS);
  // Then one group per cylinder c (0-based) from n_fixed_in + n_per_cylinder c,
  // named mdot_iv_1, Hdot_iv_1, ... for the first.
  HILSIM_PORTS(InPerCylinder, n_per_cylinder, kInputsPerCylinder, HILSIM_AIRPATH_CYLINDER_INPUTS);
  HILSIM_PORTS(X, n_x, kStates, HILSIM_AIRPATH_STATES);
  HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_AIRPATH_OUTPUTS);
  enum G : std::size_t {
    throttle_at_min, throttle_at_max, wastegate_at_min, wastegate_at_max,
    cam_in_at_min, cam_in_at_max, cam_ex_at_min, cam_ex_at_max,
    throttle_choked, wastegate_choked, n_g
  };

  Airpath(std::string name, const AirpathParameters& params, std::size_t cylinders);

  bool has_direct_feedthrough() const override { return false; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;
  void outputs_and_derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                               std::span<double> y, std::span<double> dx) const override;
  void event_indicators(double t_s, std::span<const double> x, std::span<const double> u,
                        std::span<double> g) const override;

 private:
  // What the state alone gives: pressures, the component flows and powers.
  struct Flows {
    double p_af, p_c, p_ic, p_im, p_em, p_t;
    double mdot_af, mdot_c, T_c_out, eta_c, pi_c, P_c;
    double mdot_ic, T_cooled, mdot_th, mdot_t, T_t_out, P_t, mdot_wg, mdot_exh;
  };
  // The two halves of the model, from one evaluation of the flows.
  void rates(const Flows& f, std::span<const double> x, std::span<const double> u, std::span<double> dx) const;
  void signals(const Flows& f, std::span<const double> x, std::span<double> y) const;
  // The flows at x, evaluated once per state (memo.hpp): in a diagram the
  // cylinders need the outputs before the airpath's derivatives can have
  // their flows, so both are asked for at the same x.
  const Flows& flows(std::span<const double> x) const;
  Flows evaluate(std::span<const double> x) const;
  double pressure(std::span<const double> x, X m, X T, double V_m3) const;

  AirpathParameters p_;
  std::size_t cylinders_;
  Orifice throttle_orifice_, wastegate_orifice_, leak_orifice_;
  mutable Memo<Flows, n_x> flows_;
};

}  // namespace hilsim::models::engine
