#include "hilsim/solvers/fixed_step.hpp"

#include <cmath>

namespace hilsim::solvers {

StepResult FixedStepIntegrator::do_advance(double t_s, double t_end_s,
                                           std::span<const double> u,
                                           std::span<double> x) {
  // Equal steps no longer than step_s; the 1e-9 keeps a step that divides
  // the interval exactly from being split in two by rounding.
  const double span_s = t_end_s - t_s;
  const auto n = static_cast<long>(std::ceil(span_s / settings_.step_s - 1e-9));
  const double h_s = span_s / static_cast<double>(n);
  for (long i = 0; i < n; ++i) {
    do_step(t_s + static_cast<double>(i) * h_s, h_s, u, x);
    record_step(h_s);
  }
  return {};
}

ExplicitEuler::ExplicitEuler(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)), k_(system.num_states()) {}

void ExplicitEuler::do_step(double t_s, double h_s, std::span<const double> u,
                            std::span<double> x) {
  rhs(t_s, x, u, k_);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += h_s * k_[i];
}

RungeKutta4::RungeKutta4(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)),
      k1_(system.num_states()), k2_(system.num_states()), k3_(system.num_states()),
      k4_(system.num_states()), xs_(system.num_states()) {}

void RungeKutta4::do_step(double t_s, double h_s, std::span<const double> u,
                          std::span<double> x) {
  const std::size_t n = x.size();
  rhs(t_s, x, u, k1_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + 0.5 * h_s * k1_[i];
  rhs(t_s + 0.5 * h_s, xs_, u, k2_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + 0.5 * h_s * k2_[i];
  rhs(t_s + 0.5 * h_s, xs_, u, k3_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + h_s * k3_[i];
  rhs(t_s + h_s, xs_, u, k4_);
  for (std::size_t i = 0; i < n; ++i)
    x[i] += h_s / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
}

}  // namespace hilsim::solvers
