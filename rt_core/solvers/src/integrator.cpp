#include "hilsim/solvers/integrator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hilsim/solvers/cvode_integrator.hpp"
#include "hilsim/solvers/fixed_step.hpp"
#include "hilsim/solvers/linearly_implicit.hpp"

namespace hilsim::solvers {

std::vector<std::string> known_methods() {
  return {"euler", "rk4", "linearly_implicit_euler", "cvode_bdf", "cvode_adams"};
}

Integrator::Integrator(const models::Subsystem& system, SolverSettings settings)
    : system_(system),
      settings_(std::move(settings)),
      side_(system.num_event_indicators(), 0),
      crossed_(system.num_event_indicators(), models::Crossing::none),
      none_(system.num_event_indicators(), models::Crossing::none),
      g_(system.num_event_indicators()),
      u_t_(system.num_inputs()),
      step_hook_(system.needs_step_completed()) {}

void Integrator::set_indicator_sides(std::span<const signed char> sides) {
  if (sides.size() != side_.size())
    throw std::invalid_argument(std::to_string(sides.size()) + " event indicator sides for '" +
                                std::string(system_.name()) + "', which has " + std::to_string(side_.size()));
  std::copy(sides.begin(), sides.end(), side_.begin());
}

void Integrator::apply_scheduled_event(double t_s, std::span<double> x) {
  system_.discrete_update(t_s, x, inputs_at(t_s), none_);
  ++stats_.events_located;
  on_discrete_update();
  if (g_.empty()) return;
  system_.event_indicators(t_s, x, inputs_at(t_s), g_);
  for (std::size_t i = 0; i < g_.size(); ++i) side_[i] = side_of(g_[i]);
}

bool Integrator::completed_step(double t_s, std::span<double> x) {
  if (!step_hook_ || !system_.step_completed(t_s, x, inputs_at(t_s))) return false;
  apply_scheduled_event(t_s, x);
  return true;
}

bool Integrator::apply_crossings(double t_s, std::span<double> x, std::span<const double> g) {
  bool any = false;
  for (std::size_t i = 0; i < side_.size(); ++i) {
    const signed char now = side_of(g[i]);
    crossed_[i] = models::Crossing::none;
    if (side_[i] != 0 && now != side_[i]) {
      crossed_[i] = now > 0 ? models::Crossing::rising : models::Crossing::falling;
      any = true;
    }
    side_[i] = now;
  }
  if (any) {
    system_.discrete_update(t_s, x, inputs_at(t_s), crossed_);
    ++stats_.events_located;
    on_discrete_update();
  }
  return any;
}

StepResult Integrator::advance(double t_s, double t_end_s, std::span<const double> u,
                               std::span<double> x, std::span<const double> du_per_s) {
  if (x.size() != system_.num_states() || u.size() != system_.num_inputs() ||
      (!du_per_s.empty() && du_per_s.size() != u.size())) {
    throw std::invalid_argument("Integrator::advance: state or input size mismatch for '" +
                                std::string(system_.name()) + "'");
  }
  u0_ = u, du_ = du_per_s, t_hold_s_ = t_s;
  if (!(t_end_s > t_s)) return {};
  // A time event this close is due now: an interval shorter than rounding
  // cannot be integrated (and an FMU's 1.0 s meets a grid's 0.99999... s).
  auto due = [](double t_event, double t) { return t_event <= t + 1e-12 * std::max(1.0, std::abs(t)); };
  double t = t_s;
  double t_event = system_.next_time_event_s();
  for (;;) {
    if (due(t_event, t)) {
      // At the event's own time, which may be a rounding past t: the
      // subsystem compares the two.
      t = std::max(t, t_event);
      apply_scheduled_event(t, x);
      if (const char* why = system_.failure()) return {false, -1, why};
      t_event = system_.next_time_event_s();
      if (due(t_event, t)) return {false, -2, "the subsystem's next time event did not move past its last"};
      if (system_.terminate_requested()) return {true, 0, "", true};
    }
    if (t >= t_end_s || due(t_end_s, t)) return {};
    const double t_to = std::min(t_event, t_end_s);
    const StepResult r = do_advance(t, t_to, x);
    if (const char* why = system_.failure()) return {false, -1, why};
    if (!r.ok) return r;
    if (system_.terminate_requested()) return {true, 0, "", true};
    t = t_to;
    t_event = system_.next_time_event_s();  // an event inside the interval may have moved it
  }
}

void Integrator::rhs(double t_s, std::span<const double> x, std::span<double> dx) {
  ++stats_.rhs_evaluations;
  system_.derivatives(t_s, x, inputs_at(t_s), dx);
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
  if (!(settings.rtol > 0.0)) throw std::invalid_argument("rtol must be > 0");
  if (!(settings.atol > 0.0)) throw std::invalid_argument("atol must be > 0");
  if (settings.max_order < 0) throw std::invalid_argument("max_order must be >= 0");
  if (settings.max_steps < 1) throw std::invalid_argument("max_steps must be >= 1");
  if (settings.jacobian_refresh < 1) throw std::invalid_argument("jacobian_refresh must be >= 1");
  if (settings.jacobian.learn < 1) throw std::invalid_argument("jacobian_learn must be >= 1");
  if (settings.jacobian.check_every < 0) throw std::invalid_argument("jacobian_check_every must be >= 0");
  if (settings.linear_solver != "dense" && settings.linear_solver != "klu")
    throw std::invalid_argument("linear_solver must be dense or klu, not '" + settings.linear_solver + "'");
  if (settings.jacobian_max_age < 0) throw std::invalid_argument("jacobian_max_age must be >= 0");
  if (settings.method == "euler") return std::make_unique<ExplicitEuler>(system, settings);
  if (settings.method == "rk4") return std::make_unique<RungeKutta4>(system, settings);
  if (settings.method == "linearly_implicit_euler")
    return std::make_unique<LinearlyImplicitEuler>(system, settings);
  // CVODE needs states to integrate; a partition without (an FMU of discrete
  // outputs and time events, held states only) is stepped at step_s for its
  // indicators and step events.
  const bool cvode = settings.method == "cvode_bdf" || settings.method == "cvode_adams";
  const bool nothing_to_integrate =
      std::all_of(system.states().begin(), system.states().end(), [](const models::Port& p) { return p.held; });
  if (cvode && nothing_to_integrate) return std::make_unique<ExplicitEuler>(system, settings);
  if (settings.method == "cvode_bdf") return std::make_unique<CvodeIntegrator>(system, settings, CvodeIntegrator::Method::bdf);
  if (settings.method == "cvode_adams")
    return std::make_unique<CvodeIntegrator>(system, settings, CvodeIntegrator::Method::adams);
  throw std::invalid_argument("unknown solver '" + settings.method + "'");
}

}  // namespace hilsim::solvers
