#include "hilsim/models/engine/sensors.hpp"

#include <numbers>

#include "hilsim/models/engine/gas_dynamics.hpp"

namespace hilsim::models::engine {

SensorParameters SensorParameters::read(const ParameterSet& p) {
  SensorParameters s;
  s.read_declared(p);
  return s;
}

Sensors::Sensors(std::string name, const SensorParameters& params, std::size_t cylinders)
    : Component(std::move(name), make_ports(kStates), make_ports(kInputs, kInputsPerCylinder, cylinders),
                make_ports(kOutputs), n_g),
      p_(params),
      cylinders_(cylinders) {}

double Sensors::indicated_torque(std::span<const double> u) const {
  double tau = 0.0;
  for (std::size_t c = 0; c < cylinders_; ++c) tau += u[tau_ind_first + c];
  return tau;
}

void Sensors::initial_state(std::span<double> x) const {
  std::fill(x.begin(), x.end(), 0.0);
  x[lambda_d1] = x[lambda_d2] = x[lambda_d3] = x[lambda_s] = 1.0;
  x[T_em_s] = p_.init_T_exhaust_K;
}

void Sensors::derivatives(double, std::span<const double> x, std::span<const double> u,
                          std::span<double> dx) const {
  // Transport delay as three equal lags (an Erlang approximation), then
  // the sensor's own first-order lag.
  const double stage_tau = p_.lambda_delay_s / 3.0;
  dx[lambda_d1] = (u[lambda_em] - x[lambda_d1]) / stage_tau;
  dx[lambda_d2] = (x[lambda_d1] - x[lambda_d2]) / stage_tau;
  dx[lambda_d3] = (x[lambda_d2] - x[lambda_d3]) / stage_tau;
  dx[lambda_s] = (x[lambda_d3] - x[lambda_s]) / p_.lambda_tau_s;
  dx[T_em_s] = (u[T_em] - x[T_em_s]) / p_.T_exhaust_tau_s;
  dx[E_brake] = (indicated_torque(u) - u[tau_friction]) * u[omega];
  dx[E_brake_cycle_start] = 0.0;
  dx[torque_avg] = 0.0;
  dx[E_ind] = indicated_torque(u) * u[omega];
  dx[E_ind_cycle_start] = 0.0;
  dx[torque_ind_avg] = 0.0;
}

void Sensors::outputs(double, std::span<const double> x, std::span<const double> u,
                      std::span<double> y) const {
  constexpr double rpm_per_rad_s = 30.0 / std::numbers::pi;
  y[y_map] = u[p_im];
  y[y_T_im] = u[T_im];
  y[y_boost] = u[p_boost];
  y[y_p_em] = u[p_em];
  y[y_T_em] = x[T_em_s];
  y[y_maf] = u[mdot_c];
  y[y_turbo_rpm] = u[omega_tc] * rpm_per_rad_s;
  y[y_lambda] = x[lambda_s];
  y[y_throttle] = u[throttle];
  y[y_wastegate] = u[wastegate];
  y[y_cam_in] = u[cam_in];
  y[y_cam_ex] = u[cam_ex];
  y[y_speed_rpm] = u[omega] * rpm_per_rad_s;
  y[y_crank_deg] = cycle_angle(u[theta]) * 180.0 / std::numbers::pi;
  y[y_torque_ind] = indicated_torque(u);
  y[y_torque_brake] = indicated_torque(u) - u[tau_friction];
  y[y_torque_brake_avg] = x[torque_avg];
  y[y_afr] = x[lambda_s] * p_.afr_stoich;  // what a wide-band controller reports
  y[y_torque_ind_avg] = x[torque_ind_avg];
}

void Sensors::event_indicators(double, std::span<const double>, std::span<const double> u,
                               std::span<double> g) const {
  g[first_half_cycle] = cycle_window_.indicator(HalfAngle(u[theta]), 0.0, 2.0 * std::numbers::pi);
}

void Sensors::discrete_update(double, std::span<double> x, std::span<const double>,
                              std::span<const Crossing> crossed) const {
  if (crossed[first_half_cycle] != Crossing::rising) return;
  // Mean torques over the cycle just ended: work / 4 pi.
  x[torque_avg] = (x[E_brake] - x[E_brake_cycle_start]) / (4.0 * std::numbers::pi);
  x[E_brake_cycle_start] = x[E_brake];
  x[torque_ind_avg] = (x[E_ind] - x[E_ind_cycle_start]) / (4.0 * std::numbers::pi);
  x[E_ind_cycle_start] = x[E_ind];
}

}  // namespace hilsim::models::engine
