#include "hilsim/solvers/integrator.hpp"

#include <algorithm>
#include <stdexcept>

#include "hilsim/solvers/fixed_step.hpp"

namespace hilsim::solvers {

std::vector<std::string> known_methods() { return {"euler", "rk4"}; }

Integrator::Integrator(const models::Subsystem& system, SolverSettings settings)
    : system_(system), settings_(std::move(settings)) {}

StepResult Integrator::advance(double t_s, double t_end_s,
                               std::span<const double> u, std::span<double> x) {
  if (x.size() != system_.num_states() || u.size() != system_.num_inputs()) {
    throw std::invalid_argument("Integrator::advance: state or input size mismatch for '" +
                                std::string(system_.name()) + "'");
  }
  if (!(t_end_s > t_s)) return {};
  return do_advance(t_s, t_end_s, u, x);
}

void Integrator::rhs(double t_s, std::span<const double> x,
                     std::span<const double> u, std::span<double> dx) {
  ++stats_.rhs_evaluations;
  system_.derivatives(t_s, x, u, dx);
}

void Integrator::record_step(double h_s) {
  stats_.min_step_s = stats_.steps ? std::min(stats_.min_step_s, h_s) : h_s;
  stats_.max_step_s = std::max(stats_.max_step_s, h_s);
  stats_.sum_step_s += h_s;
  ++stats_.steps;
}

std::unique_ptr<Integrator> make_integrator(const models::Subsystem& system,
                                            const SolverSettings& settings) {
  if (!(settings.step_s > 0.0)) throw std::invalid_argument("step_s must be > 0");
  if (settings.method == "euler") return std::make_unique<ExplicitEuler>(system, settings);
  if (settings.method == "rk4") return std::make_unique<RungeKutta4>(system, settings);
  throw std::invalid_argument("unknown solver '" + settings.method + "'");
}

}  // namespace hilsim::solvers
