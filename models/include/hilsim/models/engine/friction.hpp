// Engine friction, Chen-Flynn (docs/engine-model.md):
//   FMEP = A + B p_max + C Sp + D Sp^2,  tau_f = FMEP V_d / (4 pi),
// with p_max the mean of the cylinders' peak pressures of the last cycle.
#pragma once

#include <string>
#include <vector>

#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models::engine {

struct FrictionParameters {
  double A_Pa, B, C_Pa_s_m, D_Pa_s2_m2, stroke_m, displacement_m3;
  static FrictionParameters read(const ParameterSet& p, double stroke_m, double displacement_m3);
};

class Friction final : public Subsystem {
 public:
  enum In : std::size_t { omega, p_peak_first };  // then one p_peak per cylinder
  enum Y : std::size_t { y_tau_friction, y_fmep, n_y };

  Friction(std::string name, const FrictionParameters& params, std::size_t cylinders);

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return {}; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  bool has_direct_feedthrough() const override { return true; }

  void initial_state(std::span<double>) const override {}
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void outputs(double t_s, std::span<const double> x, std::span<const double> u,
               std::span<double> y) const override;

 private:
  std::string name_;
  FrictionParameters p_;
  std::size_t cylinders_;
  std::vector<Port> inputs_, outputs_;
};

}  // namespace hilsim::models::engine
