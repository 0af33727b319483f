// The engine's ECU-facing signals (docs/engine-model.md, "Sensors"): MAP,
// boost, exhaust pressure and temperature (thermocouple lag), MAF, turbo
// speed, wide-band lambda (transport delay as three equal first-order
// stages, then the sensor lag), actuator positions, engine speed, and brake
// and indicated torque both instantaneous and averaged over each 720-degree
// cycle (held, updated at the cycle-start event), AFR from the lambda sensor.
#pragma once

#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/engine/gas_dynamics.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// Parameters, in order: X(field, key, unit, min, max, source[, default]) (parameters.hpp).
#define HILSIM_SENSORS_PARAMETERS(X)                                                \
  X(lambda_delay_s, "sensors.lambda_transport_delay_s", "s", 1e-3, 1, kSensorsDoc)   \
  X(lambda_tau_s, "sensors.lambda_tau_s", "s", 1e-3, 1, kSensorsDoc)                 \
  X(T_exhaust_tau_s, "sensors.T_exhaust_tau_s", "s", 1e-3, 10, kSensorsDoc)          \
  X(init_T_exhaust_K, kInitialExhaustTemperature)                                    \
  X(afr_stoich, kAfrStoich)
struct SensorParameters {
  double lambda_delay_s, lambda_tau_s, T_exhaust_tau_s, init_T_exhaust_K, afr_stoich;
  HILSIM_PARAMETERS(HILSIM_SENSORS_PARAMETERS);
  static SensorParameters read(const ParameterSet& p);
};

// Ports, in order: X(index, name, unit[, integral[, nominal]]).
#define HILSIM_SENSORS_INPUTS(X)                                                                  \
  X(p_im, "p_im", "Pa") X(T_im, "T_im", "K") X(p_boost, "p_boost", "Pa") X(p_em, "p_em", "Pa")    \
  X(T_em, "T_em", "K") X(lambda_em, "lambda_em", "1") X(mdot_c, "mdot_c", "kg/s")                 \
  X(omega_tc, "omega_tc", "rad/s") X(throttle, "throttle", "%") X(wastegate, "wastegate", "1")    \
  X(cam_in, "cam_in", "deg") X(cam_ex, "cam_ex", "deg") X(omega, "omega", "rad/s")                \
  X(theta, "theta", "rad") X(tau_friction, "tau_friction", "N m")
#define HILSIM_SENSORS_STATES(X)                                                                  \
  X(lambda_d1, "lambda_d1", "1", "", 1.0) X(lambda_d2, "lambda_d2", "1", "", 1.0)                 \
  X(lambda_d3, "lambda_d3", "1", "", 1.0) X(lambda_s, "lambda", "1", "", 1.0)                     \
  X(T_em_s, "T_em", "K", "", 1000.0) X(E_brake, "E_brake", "J", "", 1000.0)                       \
  X(E_brake_cycle_start, "E_brake_cycle_start", "J", "", 1000.0, {}, kHeld)                        \
  X(torque_avg, "torque_brake_avg", "N m", "", 100.0, {}, kHeld) X(E_ind, "E_ind", "J", "", 1000.0) \
  X(E_ind_cycle_start, "E_ind_cycle_start", "J", "", 1000.0, {}, kHeld)                            \
  X(torque_ind_avg, "torque_ind_avg", "N m", "", 100.0, {}, kHeld)
#define HILSIM_SENSORS_OUTPUTS(X)                                                                 \
  X(y_map, "map", "Pa") X(y_T_im, "T_im", "K") X(y_boost, "boost", "Pa") X(y_p_em, "p_em", "Pa")  \
  X(y_T_em, "T_em", "K") X(y_maf, "maf", "kg/s") X(y_turbo_rpm, "turbo_speed", "rpm")             \
  X(y_lambda, "lambda", "1") X(y_throttle, "throttle", "%") X(y_wastegate, "wastegate", "1")      \
  X(y_cam_in, "cam_in", "deg") X(y_cam_ex, "cam_ex", "deg") X(y_speed_rpm, "engine_speed", "rpm") \
  X(y_crank_deg, "crank_angle", "deg") X(y_torque_ind, "torque_ind", "N m")                       \
  X(y_torque_brake, "torque_brake", "N m") X(y_torque_brake_avg, "torque_brake_avg", "N m", "", 1.0, {}, kHeld) \
  X(y_afr, "afr", "1") X(y_torque_ind_avg, "torque_ind_avg", "N m", "", 1.0, {}, kHeld)

class Sensors final : public Component {
 public:
  HILSIM_PORTS(In, tau_ind_first, kInputs, HILSIM_SENSORS_INPUTS);
  // Then one per cylinder: tau_ind_1, tau_ind_2, ...
  static constexpr PortSpec kInputsPerCylinder[] = {{"tau_ind", "N m"}};
  HILSIM_PORTS(X, n_x, kStates, HILSIM_SENSORS_STATES);
  HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_SENSORS_OUTPUTS);
  enum G : std::size_t { first_half_cycle, n_g };  // falls at 360, rises at 720 = 0: a new cycle

  Sensors(std::string name, const SensorParameters& params, std::size_t cylinders);

  bool has_direct_feedthrough() const override { return true; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;
  void event_indicators(double t_s, std::span<const double> x, std::span<const double> u,
                        std::span<double> g) const override;
  void discrete_update(double t_s, std::span<double> x, std::span<const double> u,
                       std::span<const Crossing> crossed) const override;
  // The cycle's mean torques are sampled into held states.
  EventKind event_kind(std::size_t, Crossing) const override { return EventKind::sample; }

 private:
  double indicated_torque(std::span<const double> u) const;

  SensorParameters p_;
  std::size_t cylinders_;
  mutable CycleWindow cycle_window_;
};

}  // namespace hilsim::models::engine
