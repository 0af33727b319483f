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

#include "hilsim/models/engine/gas_dynamics.hpp"
#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models::engine {

// Parameters shared by all cylinders; read from the `gas`, `fuel`,
// `geometry`, `valves`, `combustion`, `heat_transfer`, `injection` and
// `cylinder_init` sections of the engine parameter file.
struct CylinderParameters {
  Gas fresh, burned;                 // fresh charge (air + fuel vapour), burned gas
  double lhv_J_kg, afr_stoich;
  double bore_m, stroke_m, rod_m, compression_ratio, p_crankcase_Pa;
  struct Valve {
    int count;
    double diameter_m, lift_max_m, open_deg, close_deg;
  } intake, exhaust;
  double cd_zero_lift, cd_slope_per_l_over_d, psi_linear_above;
  double wiebe_a, wiebe_m, burn_duration_deg, ignition_delay_deg, combustion_efficiency;
  double woschni_c1_gas_exchange, woschni_c1_closed, woschni_c2_m_sK, woschni_scale;
  double T_head_K, T_liner_K, T_piston_K;
  double injector_flow_kg_s, soi_deg, film_fraction, film_tau_s, port_volume_m3;
  double peak_pressure_sample_deg;
  double init_p_Pa, init_T_K, init_residual_fraction;

  static CylinderParameters read(const ParameterSet& p);
  double displacement_m3() const;
};

class Cylinder final : public Subsystem {
 public:
  // Inputs, in order.
  enum In : std::size_t { p_im, T_im, p_em, T_em, F_em, omega, cam_in, cam_ex, spark_adv, fuel_mass, n_in };
  // States, in order.
  enum X : std::size_t {
    theta, m_air, m_fuel, m_burned, U, m_film, m_vapour,
    m_iv, H_iv, m_ev, H_ev, F_ev, J_ind, m_inj,      // integrals since t = 0
    W, W_bdc, m_fb, m_fb_bdc,                         // work and burned fuel, with their
    imep_net, imep_gross, eta_ig,                     //   samples at BDC and the cycle figures
    p_ivc, V_ivc, T_ivc, lambda_trapped, m_trapped,   // held at IVC
    p_peak,                                           // held at the peak-pressure angle
    n_x
  };
  enum Y : std::size_t {
    y_p, y_T, y_V, y_theta_deg, y_x_burned,
    y_mdot_iv, y_m_iv, y_Hdot_iv, y_H_iv, y_mdot_ev, y_m_ev, y_Hdot_ev, y_H_ev, y_Fdot_ev, y_F_ev,
    y_tau_ind, y_J_ind, y_imep_net, y_imep_gross, y_eta_ig, y_lambda_trapped, y_m_trapped,
    y_p_peak, y_m_total, y_m_injected, n_y
  };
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

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return states_; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  std::size_t num_event_indicators() const override { return n_g; }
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

  double volume_m3(double theta_rad) const;

 private:
  // Everything derivatives() and outputs() both need, from one evaluation.
  struct Flows;
  // The two halves of the model, from one evaluation of the flows.
  void rates(const Flows& f, std::span<const double> x, std::span<const double> u, std::span<double> dx) const;
  void signals(const Flows& f, std::span<const double> x, std::span<double> y) const;
  Flows evaluate(std::span<const double> x, std::span<const double> u) const;
  double valve_lift_m(const CylinderParameters::Valve& v, double theta_mod_rad, double shift_deg) const;
  double soc_deg(std::span<const double> u) const;
  double injection_duration_rad(std::span<const double> u) const;

  std::string name_;
  CylinderParameters p_;
  double theta0_rad_;
  double piston_area_m2_, crank_radius_m_, V_clearance_m3_, V_displaced_m3_;
  Orifice intake_orifice_, exhaust_orifice_;
  std::array<Port, n_x> states_;
  std::array<Port, n_in> inputs_;
  std::array<Port, n_y> outputs_;
};

}  // namespace hilsim::models::engine
