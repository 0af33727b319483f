// The crankshaft (docs/engine-model.md, "Crankshaft, friction and load").
// Dynamometer mode: a speed-controlled dyno holds the engine at the speed
// setpoint (first-order speed loop). Free mode:
//   J_e domega/dt = sum tau_ind - tau_friction - tau_load.
// The crank angle integrates the speed either way. Outputs depend on the
// state only, so the cylinders can read the speed without a loop.
#pragma once

#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

struct CrankshaftParameters {
  bool free_running;
  double inertia_kgm2, dyno_tau_s, speed0_rpm, theta0_deg;
  static CrankshaftParameters read(const ParameterSet& p);
};

// Ports, in order: X(index, name, unit[, integral[, nominal]]).
#define HILSIM_CRANKSHAFT_INPUTS(X)                                                               \
  X(speed_setpoint, "speed_setpoint", "rpm") X(load_torque, "load_torque", "N m")                 \
  X(tau_friction, "tau_friction", "N m")
#define HILSIM_CRANKSHAFT_STATES(X) X(theta, "theta", "rad", "", 10.0) X(omega, "omega", "rad/s", "", 300.0)
#define HILSIM_CRANKSHAFT_OUTPUTS(X)                                                              \
  X(y_theta, "theta", "rad") X(y_theta_deg, "theta_deg", "deg") X(y_omega, "omega", "rad/s")      \
  X(y_speed_rpm, "speed_rpm", "rpm")

class Crankshaft final : public Component {
 public:
  HILSIM_PORTS(In, tau_ind_first, kInputs, HILSIM_CRANKSHAFT_INPUTS);
  // Then one per cylinder: tau_ind_1, tau_ind_2, ...
  static constexpr PortSpec kInputsPerCylinder[] = {{"tau_ind", "N m"}};
  HILSIM_PORTS(X, n_x, kStates, HILSIM_CRANKSHAFT_STATES);
  HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_CRANKSHAFT_OUTPUTS);

  Crankshaft(std::string name, const CrankshaftParameters& params, std::size_t cylinders);

  bool has_direct_feedthrough() const override { return false; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;

 private:
  CrankshaftParameters p_;
};

}  // namespace hilsim::models::engine
