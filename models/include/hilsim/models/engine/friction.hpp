// Engine friction, Chen-Flynn (docs/engine-model.md):
//   FMEP = A + B p_max + C Sp + D Sp^2,  tau_f = FMEP V_d / (4 pi),
// with p_max the mean of the cylinders' peak pressures of the last cycle.
#pragma once

#include <string>

#include "hilsim/models/component.hpp"
#include "hilsim/models/engine/engine_parameters.hpp"
#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

// Parameters, in order: X(field, key, unit, min, max, source[, default]) (parameters.hpp).
#define HILSIM_FRICTION_PARAMETERS(X)                                       \
  X(A_Pa, "friction.A_Pa", "Pa", 0, 5e5, kCrankshaftDoc)                     \
  X(B, "friction.B", "1", 0, 0.1, kCrankshaftDoc)                            \
  X(C_Pa_s_m, "friction.C_Pa_s_m", "Pa s/m", 0, 1e5, kCrankshaftDoc)         \
  X(D_Pa_s2_m2, "friction.D_Pa_s2_m2", "Pa s2/m2", 0, 1e4, kCrankshaftDoc)
struct FrictionParameters {
  double A_Pa, B, C_Pa_s_m, D_Pa_s2_m2;
  HILSIM_PARAMETERS(HILSIM_FRICTION_PARAMETERS);
  double stroke_m, displacement_m3;  // the cylinders'
  static FrictionParameters read(const ParameterSet& p, double stroke_m, double displacement_m3);
};

// Ports, in order: X(index, name, unit[, integral[, nominal]]); no states.
#define HILSIM_FRICTION_INPUTS(X) X(omega, "omega", "rad/s")
#define HILSIM_FRICTION_OUTPUTS(X) X(y_tau_friction, "tau_friction", "N m") X(y_fmep, "fmep", "Pa")

class Friction final : public Component {
 public:
  HILSIM_PORTS(In, p_peak_first, kInputs, HILSIM_FRICTION_INPUTS);
  // Then one per cylinder: p_peak_1, p_peak_2, ...
  static constexpr PortSpec kInputsPerCylinder[] = {{"p_peak", "Pa"}};
  HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_FRICTION_OUTPUTS);

  Friction(std::string name, const FrictionParameters& params, std::size_t cylinders);

  bool has_direct_feedthrough() const override { return true; }

  void initial_state(std::span<double>) const override {}
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;

 private:
  FrictionParameters p_;
  std::size_t cylinders_;
};

}  // namespace hilsim::models::engine
