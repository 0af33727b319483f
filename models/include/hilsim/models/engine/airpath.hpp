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
#include <vector>

#include "hilsim/models/engine/gas_dynamics.hpp"
#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models::engine {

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

  static AirpathParameters read(const ParameterSet& p);
};

class Airpath final : public Subsystem {
 public:
  enum In : std::size_t { throttle_cmd, wastegate_cmd, cam_in_cmd, cam_ex_cmd, n_fixed_in };
  // Then, per cylinder c (0-based), at n_fixed_in + 5 c:
  enum InPerCylinder : std::size_t { mdot_iv, Hdot_iv, mdot_ev, Hdot_ev, Fdot_ev, n_per_cylinder };
  enum X : std::size_t {
    m_af, m_c, T_c, m_ic, T_ic, m_im, T_im, m_em, T_em, F_em, m_t, T_t, omega_tc,
    throttle, wastegate, cam_in, cam_ex,
    m_from_ambient, m_to_ambient, m_iv_absorbed, m_ev_absorbed,
    n_x
  };
  enum Y : std::size_t {
    y_p_af, y_p_c, y_T_c, y_p_boost, y_T_boost, y_p_im, y_T_im, y_p_em, y_T_em, y_F_em, y_lambda_em,
    y_p_t, y_T_t, y_omega_tc, y_mdot_c, y_mdot_th, y_mdot_t, y_mdot_wg,
    y_throttle, y_wastegate, y_cam_in, y_cam_ex, y_eta_c, y_pi_c, y_P_c, y_P_t,
    y_m_total, y_m_from_ambient, y_m_to_ambient, y_m_iv_absorbed, y_m_ev_absorbed,
    n_y
  };
  enum G : std::size_t {
    throttle_at_min, throttle_at_max, wastegate_at_min, wastegate_at_max,
    cam_in_at_min, cam_in_at_max, cam_ex_at_min, cam_ex_at_max,
    throttle_choked, wastegate_choked, n_g
  };

  Airpath(std::string name, const AirpathParameters& params, std::size_t cylinders);

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return states_; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  std::size_t num_event_indicators() const override { return n_g; }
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
  struct Flows;
  // The two halves of the model, from one evaluation of the flows.
  void rates(const Flows& f, std::span<const double> x, std::span<const double> u, std::span<double> dx) const;
  void signals(const Flows& f, std::span<const double> x, std::span<double> y) const;
  Flows evaluate(std::span<const double> x) const;
  double pressure(std::span<const double> x, X m, X T, double V_m3) const;

  std::string name_;
  AirpathParameters p_;
  std::size_t cylinders_;
  Orifice throttle_orifice_, wastegate_orifice_;
  std::vector<Port> states_, inputs_, outputs_;
};

}  // namespace hilsim::models::engine
