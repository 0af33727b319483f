// The crankshaft (docs/engine-model.md, "Crankshaft, friction and load").
// Dynamometer mode: a speed-controlled dyno holds the engine at the speed
// setpoint (first-order speed loop). Free mode:
//   J_e domega/dt = sum tau_ind - tau_friction - tau_load.
// The crank angle integrates the speed either way. Outputs depend on the
// state only, so the cylinders can read the speed without a loop.
#pragma once

#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/engine/engine_parameters.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// Parameters, in order: X(field, key, unit, min, max, source[, default]) (parameters.hpp).
#define HILSIM_CRANKSHAFT_PARAMETERS(X)                                           \
  X(free_running, "crankshaft.free_running", "1", 0, 1, kCrankshaftDoc, 0.0)            \
  X(inertia_kgm2, "crankshaft.inertia_kgm2", "kg m2", 1e-3, 100, kCrankshaftDoc)   \
  X(dyno_tau_s, "crankshaft.dyno_tau_s", "s", 1e-3, 10, kCrankshaftDoc)            \
  X(speed0_rpm, "crankshaft.speed0_rpm", "rpm", 100, 10000, kCrankshaftDoc)        \
  X(theta0_deg, "crankshaft.theta0_deg", "deg", 0, 720, kCrankshaftDoc)
struct CrankshaftParameters {
  bool free_running;
  double inertia_kgm2, dyno_tau_s, speed0_rpm, theta0_deg;
  HILSIM_PARAMETERS(HILSIM_CRANKSHAFT_PARAMETERS);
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
