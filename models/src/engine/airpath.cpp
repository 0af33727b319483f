#include "hilsim/models/engine/airpath.hpp"

#include <cmath>
#include <numbers>

namespace hilsim::models::engine {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

AirpathParameters AirpathParameters::read(const ParameterSet& p) {
  AirpathParameters a;
  const Gases gases = read_gases(p);
  a.air = gases.fresh();
  a.exhaust = gases.burned();
  a.read_declared(p);
  return a;
}

Airpath::Airpath(std::string name, const AirpathParameters& params, std::size_t cylinders)
    : Component(std::move(name), make_ports(kStates), make_ports(kInputs, kInputsPerCylinder, cylinders),
                make_ports(kOutputs), n_g),
      p_(params),
      cylinders_(cylinders),
      throttle_orifice_(params.throttle_gamma, params.psi_linear_above),
      wastegate_orifice_(params.exhaust.gamma, params.psi_linear_above),
      leak_orifice_(params.air.gamma, params.psi_linear_above) {}

// p = m R T / V of the volume holding mass state m at temperature state T.
double Airpath::pressure(std::span<const double> x, X m, X T, double V_m3) const {
  return x[m] * p_.air.R_J_kgK * x[T] / V_m3;
}

const Airpath::Flows& Airpath::flows(std::span<const double> x) const {
  return flows_.get(x, {}, [&] { return evaluate(x); });
}

Airpath::Flows Airpath::evaluate(std::span<const double> x) const {
  Flows f{};
  const double R = p_.air.R_J_kgK;
  const double T_amb = p_.T_ambient_K;
  f.p_af = x[m_af] * R * T_amb / p_.V_air_filter_m3;  // isothermal at ambient
  f.p_c = pressure(x, m_c, T_c, p_.V_compressor_out_m3);
  f.p_ic = pressure(x, m_ic, T_ic, p_.V_cooler_m3);
  f.p_im = pressure(x, m_im, T_im, p_.V_intake_m3);
  f.p_em = pressure(x, m_em, T_em, p_.V_exhaust_m3);
  f.p_t = pressure(x, m_t, T_t, p_.V_turbine_out_m3);

  f.mdot_af = restriction_flow(p_.H_air_filter, p_.restriction_dp_linear_Pa, p_.p_ambient_Pa, T_amb, f.p_af, T_amb);

  // Compressor (Eriksson & Nielsen 2014, ch. 8; LiU VEP4 fit):
  //   Psi_c = 2 cp T_af (Pi_c^((g-1)/g) - 1) / U^2,  U = omega_tc D_c / 2,
  //   Phi = sqrt((1 - K1 Psi_c^2) / K2),  mdot = p_af U pi D_c^2 / (2 R T_af) Phi.
  // Below Pi_c = 1 the idling wheel also passes flow as a restriction.
  const double k = (p_.compressor_gamma - 1.0) / p_.compressor_gamma;
  const double cp_c = p_.compressor_gamma * R / (p_.compressor_gamma - 1.0);
  const double omega = std::max(x[omega_tc], p_.turbo_omega_min_rad_s);
  const double U_c = omega * p_.compressor_D_m / 2.0;
  f.pi_c = f.p_c / f.p_af;
  const double pi_k = std::pow(f.pi_c, k);
  const double psi_c = 2.0 * cp_c * T_amb * (pi_k - 1.0) / (U_c * U_c);
  const double phi = std::sqrt(std::max(0.0, 1.0 - p_.compressor_K1 * std::max(psi_c, 0.0) * psi_c) /
                               p_.compressor_K2);
  f.mdot_c = f.p_af * U_c * std::numbers::pi * p_.compressor_D_m * p_.compressor_D_m / (2.0 * R * T_amb) * phi;
  if (f.pi_c < 1.0)
    f.mdot_c += restriction_flow(p_.compressor_H_windmill, p_.restriction_dp_linear_Pa, f.p_af, T_amb, f.p_c,
                                 x[T_c]);
  // Efficiency ellipse eta = eta_max - chi' Q chi, chi = [mdot_corr - opt; sqrt(Pi - 1) + 1 - opt].
  const double mdot_corr = f.mdot_c * std::sqrt(T_amb / p_.compressor_T_ref_K) / (f.p_af / p_.compressor_p_ref_Pa);
  const double chi1 = mdot_corr - p_.compressor_mdot_corr_opt;
  const double chi2 = std::sqrt(std::max(f.pi_c - 1.0, 0.0)) + 1.0 - p_.compressor_pi_opt_term;
  f.eta_c = std::max(p_.compressor_eta_min,
                     p_.compressor_eta_max - (p_.compressor_Q11 * chi1 * chi1 + 2.0 * p_.compressor_Q12 * chi1 * chi2 +
                                              p_.compressor_Q22 * chi2 * chi2));
  const double dT_isentropic = T_amb * std::max(pi_k - 1.0, 0.0);
  f.T_c_out = T_amb + dT_isentropic / f.eta_c;
  f.P_c = f.mdot_c * cp_c * dT_isentropic / f.eta_c;

  // Charge-air cooler: restriction, then T_out = T_in - eps (T_in - T_coolant).
  f.mdot_ic = restriction_flow(p_.H_cooler, p_.restriction_dp_linear_Pa, f.p_c, x[T_c], f.p_ic, x[T_ic]);
  f.T_cooled = x[T_c] - p_.cooler_effectiveness * (x[T_c] - p_.T_coolant_K);

  // Throttle: A(alpha) = a0 + a1 alpha + a2 alpha^2, alpha = (0.86 pos + 4) deg.
  const double alpha = (p_.throttle_deg_per_pct * x[throttle] + p_.throttle_closed_deg) * kDeg;
  const double A_th = std::max(0.0, p_.throttle_a0_m2 + p_.throttle_a1_m2 * alpha + p_.throttle_a2_m2 * alpha * alpha);
  f.mdot_th = throttle_orifice_.mass_flow(A_th, f.p_ic, x[T_ic], f.p_im, x[T_im], R);

  // Turbine: mdot = k1 p_em[kPa] sqrt(1 - Pi_t^k2) / sqrt(T_em), linear near Pi_t = 1;
  // eta_t = eta_max (1 - ((BSR - BSR_opt)/BSR_opt)^2).
  const double pi_t = std::min(f.p_t / f.p_em, 1.0);
  const double pi_lin = p_.turbine_pi_linear_above;
  const double root = pi_t < pi_lin ? std::sqrt(1.0 - std::pow(pi_t, p_.turbine_k2))
                                    : std::sqrt(1.0 - std::pow(pi_lin, p_.turbine_k2)) * (1.0 - pi_t) / (1.0 - pi_lin);
  f.mdot_t = p_.turbine_k1 * f.p_em * 1e-3 * root / std::sqrt(x[T_em]);
  const double cp_e = p_.exhaust.cp_J_kgK();
  const double expansion = 1.0 - std::pow(pi_t, (p_.exhaust.gamma - 1.0) / p_.exhaust.gamma);
  const double c_s = std::sqrt(2.0 * cp_e * x[T_em] * expansion);
  const double bsr = c_s > 0.0 ? omega * p_.turbine_D_m / 2.0 / c_s : 0.0;
  const double dev = (bsr - p_.turbine_bsr_opt) / p_.turbine_bsr_opt;
  const double eta_t = std::max(0.0, p_.turbine_eta_max * (1.0 - dev * dev));
  f.P_t = f.mdot_t * cp_e * x[T_em] * eta_t * expansion;
  f.T_t_out = x[T_em] * (1.0 - eta_t * expansion);

  f.mdot_wg = wastegate_orifice_.mass_flow(p_.wastegate_A_max_m2 * p_.wastegate_cd * std::clamp(x[wastegate], 0.0, 1.0),
                                           f.p_em, x[T_em], f.p_t, x[T_t], R);
  f.mdot_exh = restriction_flow(p_.H_exhaust, p_.restriction_dp_linear_Pa, f.p_t, x[T_t], p_.p_ambient_Pa,
                                p_.T_ambient_K);
  return f;
}

void Airpath::initial_state(std::span<double> x) const {
  std::fill(x.begin(), x.end(), 0.0);
  const double R = p_.air.R_J_kgK, p0 = p_.p_ambient_Pa, T0 = p_.T_ambient_K;
  auto fill = [&](X m, double V, double T) { x[m] = p0 * V / (R * T); };
  fill(m_af, p_.V_air_filter_m3, T0);
  fill(m_c, p_.V_compressor_out_m3, T0);
  fill(m_ic, p_.V_cooler_m3, T0);
  fill(m_im, p_.V_intake_m3, T0);
  fill(m_em, p_.V_exhaust_m3, p_.init_T_exhaust_K);
  fill(m_t, p_.V_turbine_out_m3, p_.init_T_exhaust_K);
  x[T_c] = x[T_ic] = x[T_im] = T0;
  x[T_em] = x[T_t] = p_.init_T_exhaust_K;
  x[F_em] = x[m_em] / (1.0 + p_.afr_stoich);  // stoichiometric exhaust
  x[omega_tc] = p_.turbo_omega0_rad_s;
}

void Airpath::derivatives(double, std::span<const double> x, std::span<const double> u,
                          std::span<double> dx) const {
  rates(flows(x), x, u, dx);
}

void Airpath::outputs(double, std::span<const double> x, std::span<const double>,
                      std::span<double> y) const {
  signals(flows(x), x, y);
}

void Airpath::outputs_and_derivatives(double, std::span<const double> x, std::span<const double> u,
                                      std::span<double> y, std::span<double> dx) const {
  const Flows& f = flows(x);
  signals(f, x, y);
  rates(f, x, u, dx);
}

void Airpath::rates(const Flows& f, std::span<const double> x, std::span<const double> u,
                    std::span<double> dx) const {
  const double cp = p_.air.cp_J_kgK(), cv = p_.air.cv_J_kgK();
  const double cp_e = p_.exhaust.cp_J_kgK(), cv_e = p_.exhaust.cv_J_kgK();
  std::fill(dx.begin(), dx.end(), 0.0);

  double iv = 0.0, Hiv = 0.0, ev = 0.0, Hev = 0.0, Fev = 0.0;
  for (std::size_t c = 0; c < cylinders_; ++c) {
    const std::size_t b = n_fixed_in + n_per_cylinder * c;
    iv += u[b + mdot_iv];
    Hiv += u[b + Hdot_iv];
    ev += u[b + mdot_ev];
    Hev += u[b + Hdot_ev];
    Fev += u[b + Fdot_ev];
  }

  // Inflow enthalpy at the upstream temperature, by the flow's sign.
  auto h_flow = [](double mdot, double cp_, double T_from, double T_to) {
    return cp_ * mdot * (mdot >= 0.0 ? T_from : T_to);
  };
  dx[m_af] = f.mdot_af - f.mdot_c;
  // Compressor outlet volume.
  dx[m_c] = f.mdot_c - f.mdot_ic;
  dx[T_c] = volume_dT(x[m_c], x[T_c], dx[m_c],
                      cp * f.mdot_c * f.T_c_out - h_flow(f.mdot_ic, cp, x[T_c], x[T_ic]), cv);
  // Cooler volume: inflow at the cooled temperature. A boost leak (a fault
  // input, so here and not in the state-only flows): a sharp-edged hole to
  // ambient, out at the volume's temperature, in at ambient's.
  const double mdot_leak = leak_orifice_.mass_flow(std::max(0.0, u[boost_leak_area]), f.p_ic, x[T_ic],
                                                   p_.p_ambient_Pa, p_.T_ambient_K, p_.air.R_J_kgK);
  dx[m_ic] = f.mdot_ic - f.mdot_th - mdot_leak;
  dx[T_ic] = volume_dT(x[m_ic], x[T_ic], dx[m_ic],
                       h_flow(f.mdot_ic, cp, f.T_cooled, x[T_ic]) - h_flow(f.mdot_th, cp, x[T_ic], x[T_im]) -
                           h_flow(mdot_leak, cp, x[T_ic], p_.T_ambient_K),
                       cv);
  // Intake manifold: throttle in, cylinders out (their enthalpy flows).
  dx[m_im] = f.mdot_th - iv;
  dx[T_im] = volume_dT(x[m_im], x[T_im], dx[m_im], h_flow(f.mdot_th, cp, x[T_ic], x[T_im]) - Hiv, cv);
  // Exhaust manifold: cylinders in, turbine and wastegate out.
  const double out_em = f.mdot_t + f.mdot_wg;
  dx[m_em] = ev - out_em;
  dx[T_em] = volume_dT(x[m_em], x[T_em], dx[m_em],
                       Hev - cp_e * x[T_em] * f.mdot_t - h_flow(f.mdot_wg, cp_e, x[T_em], x[T_t]), cv_e);
  dx[F_em] = Fev - x[F_em] / x[m_em] * out_em;
  // Turbine outlet: turbine and wastegate flows mix adiabatically.
  dx[m_t] = out_em - f.mdot_exh;
  dx[T_t] = volume_dT(x[m_t], x[T_t], dx[m_t],
                      cp_e * f.mdot_t * f.T_t_out + h_flow(f.mdot_wg, cp_e, x[T_em], x[T_t]) -
                          h_flow(f.mdot_exh, cp_e, x[T_t], p_.T_ambient_K),
                      cv_e);
  // Turbo shaft: J domega = (P_t - P_c)/omega - xi omega.
  const double omega = std::max(x[omega_tc], p_.turbo_omega_min_rad_s);
  dx[omega_tc] = ((f.P_t - f.P_c) / omega - p_.turbo_friction_Nms * x[omega_tc]) / p_.turbo_inertia_kgm2;

  dx[throttle] = actuator_rate(x[throttle], u[throttle_cmd], 0.0, 100.0, p_.throttle_tau_s);
  dx[wastegate] = actuator_rate(x[wastegate], u[wastegate_cmd], 0.0, 1.0, p_.wastegate_tau_s);
  dx[cam_in] = actuator_rate(x[cam_in], u[cam_in_cmd], 0.0, p_.cam_in_max_deg, p_.cam_tau_s);
  dx[cam_ex] = actuator_rate(x[cam_ex], u[cam_ex_cmd], 0.0, p_.cam_ex_max_deg, p_.cam_tau_s);

  dx[m_from_ambient] = f.mdot_af;
  dx[m_to_ambient] = f.mdot_exh + mdot_leak;
  dx[m_iv_absorbed] = iv;
  dx[m_ev_absorbed] = ev;
}

void Airpath::signals(const Flows& f, std::span<const double> x, std::span<double> y) const {
  y[y_p_af] = f.p_af;
  y[y_p_c] = f.p_c;
  y[y_T_c] = x[T_c];
  y[y_p_boost] = f.p_ic;
  y[y_T_boost] = x[T_ic];
  y[y_p_im] = f.p_im;
  y[y_T_im] = x[T_im];
  y[y_p_em] = f.p_em;
  y[y_T_em] = x[T_em];
  y[y_F_em] = x[F_em] / x[m_em];
  // lambda = air-equivalent / (AFR_s fuel-equivalent)
  y[y_lambda_em] = (x[m_em] - x[F_em]) / (p_.afr_stoich * x[F_em]);
  y[y_p_t] = f.p_t;
  y[y_T_t] = x[T_t];
  y[y_omega_tc] = x[omega_tc];
  y[y_mdot_c] = f.mdot_c;
  y[y_mdot_th] = f.mdot_th;
  y[y_mdot_t] = f.mdot_t;
  y[y_mdot_wg] = f.mdot_wg;
  y[y_throttle] = x[throttle];
  y[y_wastegate] = x[wastegate];
  y[y_cam_in] = x[cam_in];
  y[y_cam_ex] = x[cam_ex];
  y[y_eta_c] = f.eta_c;
  y[y_pi_c] = f.pi_c;
  y[y_P_c] = f.P_c;
  y[y_P_t] = f.P_t;
  y[y_m_total] = x[m_af] + x[m_c] + x[m_ic] + x[m_im] + x[m_em] + x[m_t];
  y[y_m_from_ambient] = x[m_from_ambient];
  y[y_m_to_ambient] = x[m_to_ambient];
  y[y_m_iv_absorbed] = x[m_iv_absorbed];
  y[y_m_ev_absorbed] = x[m_ev_absorbed];
}

void Airpath::event_indicators(double, std::span<const double> x, std::span<const double> u,
                               std::span<double> g) const {
  g[throttle_at_min] = u[throttle_cmd];
  g[throttle_at_max] = u[throttle_cmd] - 100.0;
  g[wastegate_at_min] = u[wastegate_cmd];
  g[wastegate_at_max] = u[wastegate_cmd] - 1.0;
  g[cam_in_at_min] = u[cam_in_cmd];
  g[cam_in_at_max] = u[cam_in_cmd] - p_.cam_in_max_deg;
  g[cam_ex_at_min] = u[cam_ex_cmd];
  g[cam_ex_at_max] = u[cam_ex_cmd] - p_.cam_ex_max_deg;
  // Where the orifice law switches between choked and subsonic flow. The
  // pressure ratios come straight from the states (p = m R T / V): this runs
  // after every step, and the full flow evaluation is not needed for it.
  g[throttle_choked] = pressure(x, m_im, T_im, p_.V_intake_m3) / pressure(x, m_ic, T_ic, p_.V_cooler_m3) -
                       throttle_orifice_.pi_critical();
  g[wastegate_choked] = pressure(x, m_t, T_t, p_.V_turbine_out_m3) / pressure(x, m_em, T_em, p_.V_exhaust_m3) -
                        wastegate_orifice_.pi_critical();
}

}  // namespace hilsim::models::engine
