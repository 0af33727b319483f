#include "hilsim/models/engine/friction.hpp"

#include <cmath>
#include <numbers>

namespace hilsim::models::engine {

FrictionParameters FrictionParameters::read(const ParameterSet& p, double stroke_m, double displacement_m3) {
  FrictionParameters f;
  f.read_declared(p);
  f.stroke_m = stroke_m;
  f.displacement_m3 = displacement_m3;
  return f;
}

Friction::Friction(std::string name, const FrictionParameters& params, std::size_t cylinders)
    : Component(std::move(name), {}, make_ports(kInputs, kInputsPerCylinder, cylinders), make_ports(kOutputs)),
      p_(params),
      cylinders_(cylinders) {}

void Friction::outputs(double, std::span<const double>, std::span<const double> u,
                       std::span<double> y) const {
  double p_max = 0.0;
  for (std::size_t c = 0; c < cylinders_; ++c) p_max += u[p_peak_first + c];
  p_max /= static_cast<double>(cylinders_);
  const double Sp = p_.stroke_m * std::abs(u[omega]) / std::numbers::pi;  // 2 S N / 60
  const double fmep = p_.A_Pa + p_.B * p_max + p_.C_Pa_s_m * Sp + p_.D_Pa_s2_m2 * Sp * Sp;
  y[y_fmep] = fmep;
  y[y_tau_friction] = fmep * p_.displacement_m3 / (4.0 * std::numbers::pi);
}

}  // namespace hilsim::models::engine
