#include "hilsim/models/engine/cylinder.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace hilsim::models::engine {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The cylinder's cycle angle (0 = firing TDC) in (-2 pi, 2 pi]: combustion
// straddles firing TDC.
double around_firing_tdc(double theta_mod_rad) {
  return theta_mod_rad > 2.0 * kPi ? theta_mod_rad - kCycle_rad : theta_mod_rad;
}

}  // namespace

CylinderParameters CylinderParameters::read(const ParameterSet& p) {
  CylinderParameters c;
  const Gases gases = read_gases(p);
  c.fresh = gases.fresh();
  c.burned = gases.burned();
  c.read_declared(p);
  for (auto [v, prefix] : {std::pair{&c.intake, "valves.intake."}, std::pair{&c.exhaust, "valves.exhaust."}}) {
    v->read_declared(p, prefix);
    if (v->close_deg < v->open_deg + 1) {
      std::ostringstream msg;
      msg << p.where(std::string(prefix) + "close_deg") << ": parameter '" << prefix << "close_deg' is " << v->close_deg
          << ", expected a value in [" << v->open_deg + 1 << ", 720] (at least a degree after " << prefix
          << "open_deg)";
      throw ParameterError(msg.str());
    }
  }
  return c;
}

double CylinderParameters::displacement_m3() const {
  return kPi / 4.0 * bore_m * bore_m * stroke_m;
}

Cylinder::Cylinder(std::string name, const CylinderParameters& params, double phase_deg,
                   double theta0_crank_deg)
    : Component(std::move(name), make_ports(kStates), make_ports(kInputs), make_ports(kOutputs), n_g),
      p_(params),
      theta0_rad_((theta0_crank_deg - phase_deg) * kDeg),
      piston_area_m2_(kPi / 4.0 * params.bore_m * params.bore_m),
      crank_radius_m_(params.stroke_m / 2.0),
      V_clearance_m3_(params.displacement_m3() / (params.compression_ratio - 1.0)),
      V_displaced_m3_(params.displacement_m3()),
      woschni_h_scale_(params.woschni_scale * 3.26 * std::pow(params.bore_m, -0.2)),
      intake_orifice_(params.fresh.gamma, params.psi_linear_above),
      exhaust_orifice_(params.burned.gamma, params.psi_linear_above) {}

// V = V_c + A_p (r + l - s),  s = r cos(theta) + sqrt(l^2 - r^2 sin^2(theta))
// (Heywood eq. 2.4-2.5), and
// dV/dtheta = A_p r sin(theta) (1 + r cos(theta) / sqrt(l^2 - r^2 sin^2(theta))).
Cylinder::Kinematics Cylinder::kinematics(double theta_rad) const {
  const double r = crank_radius_m_, l = p_.rod_m, sn = std::sin(theta_rad), cs = std::cos(theta_rad);
  const double root = std::sqrt(l * l - r * r * sn * sn);
  return {V_clearance_m3_ + piston_area_m2_ * (r + l - (r * cs + root)),
          piston_area_m2_ * r * sn * (1.0 + r * cs / root)};
}

double Cylinder::volume_m3(double theta_rad) const { return kinematics(theta_rad).V_m3; }

// Cosine bump between opening and closing, shifted by the cam phaser.
double Cylinder::valve_lift_m(const CylinderParameters::Valve& v, double theta_mod_rad,
                              double shift_deg) const {
  const double open = (v.open_deg + shift_deg) * kDeg, close = (v.close_deg + shift_deg) * kDeg;
  const double xi = (theta_mod_rad - open) / (close - open);
  if (xi <= 0.0 || xi >= 1.0) return 0.0;
  return v.lift_max_m * 0.5 * (1.0 - std::cos(2.0 * kPi * xi));
}

double Cylinder::soc_deg(std::span<const double> u) const {
  return -u[spark_adv] + p_.ignition_delay_deg;
}

double Cylinder::injection_duration_rad(std::span<const double> u) const {
  // At most 90 % of a cycle: the injector must close once per cycle.
  const double duration = std::max(0.0, u[fuel_mass]) / p_.injector_flow_kg_s * std::abs(u[omega]);
  return std::min(duration, 0.9 * kCycle_rad);
}

Cylinder::Flows Cylinder::evaluate(std::span<const double> x, std::span<const double> u) const {
  Flows f{};
  const double R = p_.fresh.R_J_kgK;
  f.theta_mod = cycle_angle(x[theta]);
  f.m = x[m_air] + x[m_fuel] + x[m_burned];
  f.y_air = x[m_air] / f.m;
  f.y_fuel = x[m_fuel] / f.m;
  f.y_burned = x[m_burned] / f.m;
  f.cv = (f.y_air + f.y_fuel) * p_.fresh.cv_J_kgK() + f.y_burned * p_.burned.cv_J_kgK();
  const double cp = f.cv + R;
  f.T = x[U] / (f.m * f.cv);
  const Kinematics k = kinematics(x[theta]);
  f.V = k.V_m3;
  f.p = f.m * R * f.T / f.V;
  f.dV_dtheta = k.dV_dtheta_m3;
  // Piston-pin torque (p - p_crankcase) dV/dtheta (engine-model.md, Kinematics).
  f.tau_ind = (f.p - p_.p_crankcase_Pa) * f.dV_dtheta;

  // Valves: curtain area pi D L per valve, Cd falling linearly with L/D.
  auto effective_area = [&](const CylinderParameters::Valve& v, double lift_m) {
    const double cd = p_.cd_zero_lift + p_.cd_slope_per_l_over_d * lift_m / v.diameter_m;
    return v.count * cd * kPi * v.diameter_m * lift_m;
  };
  // Intake: the intake cam advances (opens earlier), the exhaust cam retards.
  const double L_in = valve_lift_m(p_.intake, f.theta_mod, -u[cam_in]);
  const double L_ex = valve_lift_m(p_.exhaust, f.theta_mod, u[cam_ex]);
  if (L_in > 0.0) {
    const double mdot = intake_orifice_.mass_flow(effective_area(p_.intake, L_in), u[p_im], u[T_im],
                                                  f.p, f.T, R);
    if (mdot >= 0.0) {
      // Manifold air in, carrying the port vapour at the port's concentration.
      const double m_port_air = u[p_im] * p_.port_volume_m3 / (R * u[T_im]);
      f.vapour_in = mdot * x[m_vapour] / (m_port_air + x[m_vapour]);
      f.mdot_iv = mdot;
      f.Hdot_iv = p_.fresh.cp_J_kgK() * u[T_im] * mdot;
      f.dm_air += mdot;
      f.dm_fuel += f.vapour_in;
      f.dH += p_.fresh.cp_J_kgK() * u[T_im] * (mdot + f.vapour_in);
    } else {
      // Backflow: air and burned gas to the manifold, fuel back to the port.
      const double out = -mdot;
      f.fuel_backflow = f.y_fuel * out;
      f.mdot_iv = -(f.y_air + f.y_burned) * out;
      f.Hdot_iv = cp * f.T * f.mdot_iv;
      f.dm_air -= f.y_air * out;
      f.dm_fuel -= f.fuel_backflow;
      f.dm_burned -= f.y_burned * out;
      f.dH -= cp * f.T * out;
    }
  }
  if (L_ex > 0.0) {
    const double mdot = exhaust_orifice_.mass_flow(effective_area(p_.exhaust, L_ex), f.p, f.T, u[p_em],
                                                   u[T_em], R);
    if (mdot >= 0.0) {
      f.mdot_ev = mdot;
      f.Hdot_ev = cp * f.T * mdot;
      // Fuel-equivalent flow: unburned fuel plus the fuel share of burned gas.
      f.Fdot_ev = (f.y_fuel + f.y_burned / (1.0 + p_.afr_stoich)) * mdot;
      f.dm_air -= f.y_air * mdot;
      f.dm_fuel -= f.y_fuel * mdot;
      f.dm_burned -= f.y_burned * mdot;
      f.dH -= f.Hdot_ev;
    } else {
      // Exhaust backflow: burned gas and excess air of the manifold's lambda.
      const double in = -mdot;
      const double burned_share = std::clamp(u[F_em] * (1.0 + p_.afr_stoich), 0.0, 1.0);
      f.mdot_ev = mdot;
      f.Hdot_ev = -p_.burned.cp_J_kgK() * u[T_em] * in;
      f.Fdot_ev = -burned_share / (1.0 + p_.afr_stoich) * in;
      f.dm_burned += burned_share * in;
      f.dm_air += (1.0 - burned_share) * in;
      f.dH -= f.Hdot_ev;
    }
  }
  return f;
}

const Cylinder::Flows& Cylinder::flows(std::span<const double> x, std::span<const double> u) const {
  return flows_.get(x, u, [&] { return evaluate(x, u); });
}

void Cylinder::initial_state(std::span<double> x) const {
  std::fill(x.begin(), x.end(), 0.0);
  const double R = p_.fresh.R_J_kgK;
  x[theta] = theta0_rad_;
  const double V = volume_m3(theta0_rad_);
  const double m = p_.init_p_Pa * V / (R * p_.init_T_K);
  // A premixed stoichiometric charge with residual gas.
  x[m_burned] = p_.init_residual_fraction * m;
  x[m_fuel] = (m - x[m_burned]) / (1.0 + p_.afr_stoich);
  x[m_air] = m - x[m_burned] - x[m_fuel];
  const double cv = (1.0 - p_.init_residual_fraction) * p_.fresh.cv_J_kgK() +
                    p_.init_residual_fraction * p_.burned.cv_J_kgK();
  x[U] = m * cv * p_.init_T_K;
  x[p_ivc] = p_.init_p_Pa;
  x[V_ivc] = volume_m3(p_.intake.close_deg * kDeg);
  x[T_ivc] = p_.init_T_K;
  x[lambda_trapped] = 1.0;
  x[m_trapped] = m;
  x[p_peak] = p_.init_p_Pa;
}

void Cylinder::derivatives(double, std::span<const double> x, std::span<const double> u,
                          std::span<double> dx) const {
  rates(flows(x, u), x, u, dx);
}

void Cylinder::outputs(double, std::span<const double> x, std::span<const double> u,
                      std::span<double> y) const {
  signals(flows(x, u), x, y);
}

void Cylinder::outputs_and_derivatives(double, std::span<const double> x, std::span<const double> u,
                                      std::span<double> y, std::span<double> dx) const {
  const Flows& f = flows(x, u);
  signals(f, x, y);
  rates(f, x, u, dx);
}

void Cylinder::rates(const Flows& f, std::span<const double> x, std::span<const double> u,
                    std::span<double> dx) const {
  const double w = u[omega];  // rad/s
  std::fill(dx.begin(), dx.end(), 0.0);
  dx[theta] = w;
  const double dV_dt = f.dV_dtheta * w;

  // Wiebe combustion, x_b = 1 - exp(-a phi^(m+1)), phi = (theta - theta_soc)/dtheta.
  // Burning the fuel still unburned at rate (dx_b/dtheta)/(1 - x_b) =
  // a (m+1)/dtheta phi^m is the same curve with no state sampled at spark.
  const double theta_c = around_firing_tdc(f.theta_mod);
  const double soc_rad = soc_deg(u) * kDeg, burn_rad = p_.burn_duration_deg * kDeg;
  const double phi = (theta_c - soc_rad) / burn_rad;
  double mdot_burn = 0.0;
  if (phi > 0.0 && phi < 1.0) {
    const double burnable = std::min(x[m_fuel], x[m_air] / p_.afr_stoich);  // oxygen-limited
    mdot_burn = w * p_.wiebe_a * (p_.wiebe_m + 1.0) / burn_rad * std::pow(phi, p_.wiebe_m) *
                std::max(0.0, burnable) * (1.0 - std::clamp(u[misfire], 0.0, 1.0));
  }
  const double Q_comb = p_.combustion_efficiency * p_.lhv_J_kg * mdot_burn;

  // Woschni (Heywood eq. 12.19): h = 3.26 B^-0.2 p[kPa]^0.8 T^-0.55 w^0.8,
  // w = C1 Sp + C2 (V_d T_r / (p_r V_r)) (p - p_motored), reference at IVC.
  const double Sp = p_.stroke_m * std::abs(w) / kPi;  // mean piston speed 2 S N / 60
  const double evo_rad = p_.exhaust.open_deg * kDeg, ivc_rad = p_.intake.close_deg * kDeg;
  const bool gas_exchange = f.theta_mod > evo_rad + u[cam_ex] * kDeg &&
                            f.theta_mod < ivc_rad - u[cam_in] * kDeg;
  double w_gas = (gas_exchange ? p_.woschni_c1_gas_exchange : p_.woschni_c1_closed) * Sp;
  if (theta_c > soc_rad && theta_c < evo_rad) {
    const double p_motored = x[p_ivc] * std::pow(x[V_ivc] / f.V, p_.fresh.gamma);
    w_gas += p_.woschni_c2_m_sK * V_displaced_m3_ * x[T_ivc] / (x[p_ivc] * x[V_ivc]) *
             std::max(0.0, f.p - p_motored);
  }
  const double h = woschni_h_scale_ *
                   std::exp(0.8 * std::log(f.p * 1e-3 * std::max(w_gas, 1e-3)) - 0.55 * std::log(f.T));
  const double A_liner = kPi * p_.bore_m * f.V / piston_area_m2_;
  const double Q_wall = h * (piston_area_m2_ * (f.T - p_.T_head_K) + piston_area_m2_ * (f.T - p_.T_piston_K) +
                             A_liner * (f.T - p_.T_liner_K));

  // Port injection, x-tau wall film (Aquino; engine-model.md).
  double mdot_inj = 0.0;
  const double since_soi = cycle_angle(f.theta_mod - p_.soi_deg * kDeg);
  if (since_soi < injection_duration_rad(u)) mdot_inj = p_.injector_flow_kg_s * std::max(0.0, u[injector_flow_fraction]);
  const double evaporation = x[m_film] / p_.film_tau_s;
  dx[m_film] = p_.film_fraction * mdot_inj - evaporation;
  dx[m_vapour] = (1.0 - p_.film_fraction) * mdot_inj + evaporation - f.vapour_in + f.fuel_backflow;

  dx[m_air] = f.dm_air - p_.afr_stoich * mdot_burn;
  dx[m_fuel] = f.dm_fuel - mdot_burn;
  dx[m_burned] = f.dm_burned + (1.0 + p_.afr_stoich) * mdot_burn;
  // First law: dU = dQ_comb - dQ_wall - p dV + sum h mdot.
  dx[U] = Q_comb - Q_wall - f.p * dV_dt + f.dH;

  dx[m_iv] = f.mdot_iv;
  dx[H_iv] = f.Hdot_iv;
  dx[m_ev] = f.mdot_ev;
  dx[H_ev] = f.Hdot_ev;
  dx[F_ev] = f.Fdot_ev;
  dx[J_ind] = f.tau_ind;
  dx[W] = f.p * dV_dt;
  dx[m_fb] = mdot_burn;
  dx[m_inj] = mdot_inj;
}

void Cylinder::signals(const Flows& f, std::span<const double> x, std::span<double> y) const {
  y[y_p] = f.p;
  y[y_T] = f.T;
  y[y_V] = f.V;
  y[y_theta_deg] = f.theta_mod / kDeg;
  y[y_x_burned] = f.y_burned;
  y[y_mdot_iv] = f.mdot_iv;
  y[y_m_iv] = x[m_iv];
  y[y_Hdot_iv] = f.Hdot_iv;
  y[y_H_iv] = x[H_iv];
  y[y_mdot_ev] = f.mdot_ev;
  y[y_m_ev] = x[m_ev];
  y[y_Hdot_ev] = f.Hdot_ev;
  y[y_H_ev] = x[H_ev];
  y[y_Fdot_ev] = f.Fdot_ev;
  y[y_F_ev] = x[F_ev];
  y[y_tau_ind] = f.tau_ind;
  y[y_J_ind] = x[J_ind];
  y[y_imep_net] = x[imep_net];
  y[y_imep_gross] = x[imep_gross];
  y[y_eta_ig] = x[eta_ig];
  y[y_lambda_trapped] = x[lambda_trapped];
  y[y_m_trapped] = x[m_trapped];
  y[y_p_peak] = x[p_peak];
  y[y_m_total] = f.m + x[m_film] + x[m_vapour];
  y[y_m_injected] = x[m_inj];
}

void Cylinder::event_indicators(double, std::span<const double> x, std::span<const double> u,
                                std::span<double> g) const {
  const HalfAngle half(x[theta]);
  auto window = [&](G which, double open_deg, double close_deg) {
    g[which] = windows_[which].indicator(half, open_deg * kDeg, close_deg * kDeg);
  };
  window(intake_open, p_.intake.open_deg - u[cam_in], p_.intake.close_deg - u[cam_in]);
  window(exhaust_open, p_.exhaust.open_deg + u[cam_ex], p_.exhaust.close_deg + u[cam_ex]);
  window(combustion, soc_deg(u), soc_deg(u) + p_.burn_duration_deg);
  g[injection] = windows_[injection].indicator(half, p_.soi_deg * kDeg, p_.soi_deg * kDeg + injection_duration_rad(u));
  window(power_stroke, 0.0, 180.0);
  window(compression_stroke, 540.0, 720.0);
  window(after_peak, p_.peak_pressure_sample_deg, p_.exhaust.open_deg + u[cam_ex]);
}

void Cylinder::discrete_update(double, std::span<double> x, std::span<const double> u,
                               std::span<const Crossing> crossed) const {
  const bool at_ivc = crossed[intake_open] == Crossing::falling;
  const bool at_peak = crossed[after_peak] == Crossing::rising;
  const bool at_bdc_expansion = crossed[power_stroke] == Crossing::falling;
  const bool at_bdc_compression = crossed[compression_stroke] == Crossing::rising;
  if (!(at_ivc || at_peak || at_bdc_expansion || at_bdc_compression)) return;
  const Flows f = flows(x, u);  // a copy: x changes below
  if (at_ivc) {
    x[p_ivc] = f.p;
    x[V_ivc] = f.V;
    x[T_ivc] = f.T;
    x[lambda_trapped] = x[m_fuel] > 0.0 ? x[m_air] / (p_.afr_stoich * x[m_fuel]) : 0.0;
    x[m_trapped] = f.m;
  }
  if (at_peak) x[p_peak] = f.p;
  // Gross work: compression and expansion strokes (BDC 540 to BDC 180);
  // net work: the whole cycle (BDC 540 to BDC 540).
  if (at_bdc_expansion) {
    const double work = x[W] - x[W_bdc], fuel = x[m_fb] - x[m_fb_bdc];
    x[imep_gross] = work / V_displaced_m3_;
    x[eta_ig] = fuel > 0.0 ? work / (fuel * p_.lhv_J_kg) : 0.0;
  }
  if (at_bdc_compression) {
    x[imep_net] = (x[W] - x[W_bdc]) / V_displaced_m3_;
    x[W_bdc] = x[W];
    x[m_fb_bdc] = x[m_fb];
  }
}

EventKind Cylinder::event_kind(std::size_t indicator, Crossing direction) const {
  const bool rising = direction == Crossing::rising;
  switch (indicator) {
    // IVC and EVO: Woschni's c1 switches between gas exchange and closed
    // valves, and IVC sets the motored-pressure reference the RHS reads.
    // IVO and EVC: the lift rises from (falls to) zero with zero slope.
    case intake_open: return rising ? EventKind::smooth : EventKind::restart;
    case exhaust_open: return rising ? EventKind::restart : EventKind::smooth;
    // SOC: the burn rate a (m+1)/dtheta phi^m starts from zero for m > 0,
    // but Woschni's combustion term switches on there with whatever
    // p - p_motored is; EOC: the rate drops to zero from what is unburned.
    case combustion: return EventKind::restart;
    case injection: return EventKind::restart;  // the fuel flow is a rectangle
    // The peak sample feeds the friction model's fmep, whose torque the
    // crankshaft integrates; the window's end (at EVO) updates nothing.
    case after_peak: return rising ? EventKind::restart : EventKind::smooth;
    // BDC: the cycle figures into held states (TDC updates nothing).
    default: return EventKind::sample;
  }
}

}  // namespace hilsim::models::engine
