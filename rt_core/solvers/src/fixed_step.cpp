#include "hilsim/solvers/fixed_step.hpp"

#include <algorithm>
#include <cmath>

namespace hilsim::solvers {

FixedStepIntegrator::FixedStepIntegrator(const models::Subsystem& system,
                                         SolverSettings settings)
    : Integrator(system, std::move(settings)),
      g_start_(system.num_event_indicators()), g_end_(system.num_event_indicators()),
      x_start_(system.num_states()) {}

StepResult FixedStepIntegrator::do_advance(double t_s, double t_end_s, std::span<double> x) {
  // Equal steps no longer than step_s; the 1e-9 keeps a step that divides
  // the interval exactly from being split in two by rounding.
  const double span_s = t_end_s - t_s;
  const auto n = static_cast<long>(std::ceil(span_s / settings_.step_s - 1e-9));
  const double h_s = span_s / static_cast<double>(n);
  const bool events = num_indicators() > 0;
  // g_start_ holds the indicators where each step starts: evaluated once
  // here, then handed on from the end of the step before.
  if (events) {
    system_.event_indicators(t_s, x, inputs_at(t_s), g_start_);
    if (apply_crossings(t_s, x, g_start_)) system_.event_indicators(t_s, x, inputs_at(t_s), g_start_);
  }
  for (long i = 0; i < n; ++i) {
    double t = t_s + static_cast<double>(i) * h_s;
    const double t_step_end = t + h_s;
    // Each pass either finishes the step or stops at one located crossing.
    while (t < t_step_end) {
      const double h = t_step_end - t;
      std::copy(x.begin(), x.end(), x_start_.begin());
      do_step(t, h, x);
      if (!events) {
        record_step(h);
        completed_step(t_step_end, x);
        break;
      }
      system_.event_indicators(t + h, x, inputs_at(t + h), g_end_);
      // The earliest indicator to change side, by linear interpolation.
      std::size_t first = models::npos;
      double frac = 1.0;
      for (std::size_t j = 0; j < num_indicators(); ++j) {
        if (!changed_side(j, g_end_[j])) continue;
        const double dg = g_start_[j] - g_end_[j];
        const double f = dg != 0.0 ? std::clamp(g_start_[j] / dg, 0.0, 1.0) : 1.0;
        if (first == models::npos || f < frac) first = j, frac = f;
      }
      if (first == models::npos) {
        record_step(h);
        t = t_step_end;
        std::swap(g_start_, g_end_);
        if (completed_step(t, x)) system_.event_indicators(t, x, inputs_at(t), g_start_);
      } else {
        // Illinois regula falsi on g_first inside [lo, hi] (fractions of
        // the step), each try a redone step from the step's start, until the
        // bracket is 1e-3 of the step or after four tries. The update is then
        // applied at hi, past the crossing, so an event is never seen twice.
        // Each try stays half the tolerance inside the bracket: regula falsi
        // alone keeps landing on an indicator that is exactly zero around the
        // root (zero counts as the positive side, so a falling crossing is
        // never seen there) and applied it a whole step late after four tries.
        constexpr double tolerance = 1e-3;
        double lo = 0.0, g_lo = g_start_[first], hi = 1.0, g_hi = g_end_[first];
        int kept = 0;  // which end the last try replaced: -1 lo, +1 hi
        frac = std::clamp(frac, lo + 0.5 * tolerance, hi - 0.5 * tolerance);
        for (int tries = 0; tries < 4 && hi - lo > tolerance; ++tries) {
          std::copy(x_start_.begin(), x_start_.end(), x.begin());
          do_step(t, frac * h, x);
          system_.event_indicators(t + frac * h, x, inputs_at(t + frac * h), g_end_);
          const double g = g_end_[first];
          if (changed_side(first, g)) {
            hi = frac, g_hi = g;
            if (kept == 1) g_lo *= 0.5;  // the same end moved twice: halve the other
            kept = 1;
          } else {
            lo = frac, g_lo = g;
            if (kept == -1) g_hi *= 0.5;
            kept = -1;
          }
          frac = std::clamp(lo + (hi - lo) * g_lo / (g_lo - g_hi), lo + 0.5 * tolerance, hi - 0.5 * tolerance);
        }
        if (kept != 1 || hi == 1.0) {  // x is not at hi: step there again
          std::copy(x_start_.begin(), x_start_.end(), x.begin());
          do_step(t, hi * h, x);
          system_.event_indicators(t + hi * h, x, inputs_at(t + hi * h), g_end_);
        }
        record_step(hi * h);
        t = hi == 1.0 ? t_step_end : t + hi * h;
        if (apply_crossings(t, x, g_end_)) system_.event_indicators(t, x, inputs_at(t), g_end_);
        std::swap(g_start_, g_end_);
        if (completed_step(t, x)) system_.event_indicators(t, x, inputs_at(t), g_start_);
      }
    }
  }
  return {};
}

ExplicitEuler::ExplicitEuler(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)), k_(system.num_states()) {}

void ExplicitEuler::do_step(double t_s, double h_s, std::span<double> x) {
  rhs(t_s, x, k_);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += h_s * k_[i];
}

RungeKutta4::RungeKutta4(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)),
      k1_(system.num_states()), k2_(system.num_states()), k3_(system.num_states()),
      k4_(system.num_states()), xs_(system.num_states()) {}

void RungeKutta4::do_step(double t_s, double h_s, std::span<double> x) {
  const std::size_t n = x.size();
  rhs(t_s, x, k1_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + 0.5 * h_s * k1_[i];
  rhs(t_s + 0.5 * h_s, xs_, k2_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + 0.5 * h_s * k2_[i];
  rhs(t_s + 0.5 * h_s, xs_, k3_);
  for (std::size_t i = 0; i < n; ++i) xs_[i] = x[i] + h_s * k3_[i];
  rhs(t_s + h_s, xs_, k4_);
  for (std::size_t i = 0; i < n; ++i)
    x[i] += h_s / 6.0 * (k1_[i] + 2.0 * k2_[i] + 2.0 * k3_[i] + k4_[i]);
}

}  // namespace hilsim::solvers
