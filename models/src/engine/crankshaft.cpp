#include "hilsim/models/engine/crankshaft.hpp"

#include <numbers>

#include "hilsim/models/engine/gas_dynamics.hpp"

namespace hilsim::models::engine {

namespace {
constexpr double kRpm = std::numbers::pi / 30.0;  // rad/s per rpm
}  // namespace

CrankshaftParameters CrankshaftParameters::read(const ParameterSet& p) {
  CrankshaftParameters c;
  c.read_declared(p);
  return c;
}

Crankshaft::Crankshaft(std::string name, const CrankshaftParameters& params, std::size_t cylinders)
    : Component(std::move(name), make_ports(kStates), make_ports(kInputs, kInputsPerCylinder, cylinders),
                make_ports(kOutputs)),
      p_(params) {}

void Crankshaft::initial_state(std::span<double> x) const {
  x[theta] = p_.theta0_deg * std::numbers::pi / 180.0;
  x[omega] = p_.speed0_rpm * kRpm;
}

void Crankshaft::derivatives(double, std::span<const double> x, std::span<const double> u,
                             std::span<double> dx) const {
  dx[theta] = x[omega];
  if (p_.free_running) {
    double tau = -u[tau_friction] - u[load_torque];
    for (std::size_t i = tau_ind_first; i < u.size(); ++i) tau += u[i];
    dx[omega] = tau / p_.inertia_kgm2;
  } else {
    dx[omega] = (u[speed_setpoint] * kRpm - x[omega]) / p_.dyno_tau_s;
  }
}

void Crankshaft::outputs(double, std::span<const double> x, std::span<const double>,
                         std::span<double> y) const {
  y[y_theta] = x[theta];
  y[y_theta_deg] = cycle_angle(x[theta]) * 180.0 / std::numbers::pi;
  y[y_omega] = x[omega];
  y[y_speed_rpm] = x[omega] / kRpm;
}

}  // namespace hilsim::models::engine
