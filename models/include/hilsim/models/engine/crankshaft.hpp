// The crankshaft (docs/engine-model.md, "Crankshaft, friction and load").
// Dynamometer mode: a speed-controlled dyno holds the engine at the speed
// setpoint (first-order speed loop). Free mode:
//   J_e domega/dt = sum tau_ind - tau_friction - tau_load.
// The crank angle integrates the speed either way. Outputs depend on the
// state only, so the cylinders can read the speed without a loop.
#pragma once

#include <string>
#include <vector>

#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models::engine {

struct CrankshaftParameters {
  bool free_running;
  double inertia_kgm2, dyno_tau_s, speed0_rpm, theta0_deg;
  static CrankshaftParameters read(const ParameterSet& p);
};

class Crankshaft final : public Subsystem {
 public:
  enum In : std::size_t { speed_setpoint, load_torque, tau_friction, tau_ind_first };  // then one tau_ind per cylinder
  enum X : std::size_t { theta, omega, n_x };
  enum Y : std::size_t { y_theta, y_theta_deg, y_omega, y_speed_rpm, n_y };

  Crankshaft(std::string name, const CrankshaftParameters& params, std::size_t cylinders);

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return states_; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  bool has_direct_feedthrough() const override { return false; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x, std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;

 private:
  std::string name_;
  CrankshaftParameters p_;
  std::vector<Port> states_, inputs_, outputs_;
};

}  // namespace hilsim::models::engine
