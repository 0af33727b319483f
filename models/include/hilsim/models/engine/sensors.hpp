// The engine's ECU-facing signals (docs/engine-model.md, "Sensors"): MAP,
// boost, exhaust pressure and temperature (thermocouple lag), MAF, turbo
// speed, wide-band lambda (transport delay as three equal first-order
// stages, then the sensor lag), actuator positions, engine speed, and brake
// and indicated torque both instantaneous and averaged over each 720-degree
// cycle (held, updated at the cycle-start event), AFR from the lambda sensor.
#pragma once

#include <string>
#include <vector>

#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models::engine {

struct SensorParameters {
  double lambda_delay_s, lambda_tau_s, T_exhaust_tau_s, init_T_exhaust_K, afr_stoich;
  static SensorParameters read(const ParameterSet& p);
};

class Sensors final : public Subsystem {
 public:
  enum In : std::size_t {
    p_im, T_im, p_boost, p_em, T_em, lambda_em, mdot_c, omega_tc, throttle, wastegate, cam_in, cam_ex,
    omega, theta, tau_friction, tau_ind_first  // then one tau_ind per cylinder
  };
  enum X : std::size_t {
    lambda_d1, lambda_d2, lambda_d3, lambda_s, T_em_s, E_brake, E_brake_cycle_start, torque_avg,
    E_ind, E_ind_cycle_start, torque_ind_avg, n_x
  };
  enum Y : std::size_t {
    y_map, y_T_im, y_boost, y_p_em, y_T_em, y_maf, y_turbo_rpm, y_lambda, y_throttle, y_wastegate,
    y_cam_in, y_cam_ex, y_speed_rpm, y_crank_deg, y_torque_ind, y_torque_brake, y_torque_brake_avg,
    y_afr, y_torque_ind_avg, n_y
  };
  enum G : std::size_t { first_half_cycle, n_g };  // falls at 360, rises at 720 = 0: a new cycle

  Sensors(std::string name, const SensorParameters& params, std::size_t cylinders);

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
  void event_indicators(double t_s, std::span<const double> x, std::span<const double> u,
                        std::span<double> g) const override;
  void discrete_update(double t_s, std::span<double> x, std::span<const double> u,
                       std::span<const Crossing> crossed) const override;

 private:
  double indicated_torque(std::span<const double> u) const;

  std::string name_;
  SensorParameters p_;
  std::size_t cylinders_;
  std::vector<Port> states_, inputs_, outputs_;
};

}  // namespace hilsim::models::engine
