// Time integration of one subsystem, kept apart from the subsystems it
// integrates (a subsystem never knows its solver). An integrator is built
// from (subsystem, settings), allocates its scratch at construction and
// nothing afterwards.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hilsim/models/subsystem.hpp"
#include "hilsim/solvers/finite_difference_jacobian.hpp"

namespace hilsim::solvers {

struct SolverSettings {
  std::string method = "rk4";  // one of known_methods()
  double step_s = 50e-6;       // fixed step; for CVODE the longest internal step
  // CVODE: relative tolerance, and absolute tolerance as a fraction of each
  // state's nominal magnitude (Port::nominal).
  double rtol = 1e-4;
  double atol = 1e-4;
  int max_order = 0;           // CVODE: highest order, 0 = the method's (BDF 5, Adams 12)
  long max_steps = 500;        // CVODE: internal steps allowed in one communication step
  long jacobian_refresh = 20;  // linearly implicit: steps between Jacobians (and after each event)
  JacobianSettings jacobian = {};  // CVODE BDF and linearly implicit: how df/dx is differenced
  // CVODE BDF: a restart (an event, new inputs) reuses the last Jacobian
  // if it was differenced at most this many steps before (0: never). CVODE
  // itself takes a fresh one every 51 steps and after a Newton failure.
  long jacobian_max_age = 50;
  // CVODE BDF: the Newton iteration's linear solver, "dense" (SUNDIALS'
  // dense LU) or "klu" (sparse LU on the Jacobian's pattern).
  std::string linear_solver = "klu";
  // CVODE: restart at every crossing, or only where the subsystem says the
  // right-hand side jumps (models::EventKind::restart).
  bool restart_every_event = false;
  // CVODE: at a communication boundary, restart only if an input jumped by
  // more than this share of the largest magnitude it has had (0: at any
  // change). Below it CVODE takes the jump into its next step's error test.
  double input_restart_threshold = 0.0;
};

std::vector<std::string> known_methods();

struct SolverStats {
  std::uint64_t steps = 0;
  std::uint64_t rhs_evaluations = 0;
  std::uint64_t jacobian_evaluations = 0;  // differenced afresh
  std::uint64_t jacobians_reused = 0;      // CVODE BDF: the last one taken again at a restart
  std::uint64_t jacobian_pattern_growths = 0;  // grouped: checks that found entries the pattern lacked
  std::uint64_t events_located = 0;
  std::uint64_t restarts = 0;                // CVODE: re-initialisations after the first
  std::uint64_t events_without_restart = 0;  // CVODE: sample and smooth crossings (EventKind)
  std::uint64_t error_test_failures = 0;
  std::uint64_t convergence_failures = 0;
  double min_step_s = 0.0;
  double max_step_s = 0.0;
  double sum_step_s = 0.0;

  double mean_step_s() const { return steps ? sum_step_s / static_cast<double>(steps) : 0.0; }
};

// A normal outcome, not an exception: a failed step stops the run, and the
// caller reports the partition, time and flag.
struct StepResult {
  bool ok = true;
  int flag = 0;                // method-specific code (CVODE's flag)
  const char* message = "";    // static text, safe to keep
  bool terminated = false;     // the subsystem asked to end the run (ok stays true)
};

class Integrator {
 public:
  Integrator(const models::Subsystem& system, SolverSettings settings);
  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Advances x from t_s to t_end_s with the inputs u(t) = u + (t - t_s)
  // du_per_s: held constant over a communication step (zero-order hold,
  // du_per_s empty) or along a line (first-order hold). Checks sizes,
  // counts, and delegates to the method, stopping at each time event the
  // subsystem schedules to apply it there; a failure() the subsystem
  // reports fails the step with its text.
  StepResult advance(double t_s, double t_end_s, std::span<const double> u,
                     std::span<double> x, std::span<const double> du_per_s = {});

  const SolverStats& stats() const { return stats_; }
  const SolverSettings& settings() const { return settings_; }
  // The side of zero each event indicator was last seen on (+1, -1; 0: not
  // yet), which decides what the next step counts as a crossing: part of
  // what a run hands on to the one that continues it.
  std::span<const signed char> indicator_sides() const { return side_; }
  // Throws std::invalid_argument for the wrong number of indicators.
  void set_indicator_sides(std::span<const signed char> sides);
  const models::Subsystem& system() const { return system_; }

 protected:
  virtual StepResult do_advance(double t_s, double t_end_s, std::span<double> x) = 0;
  // The inputs at t under this advance's hold; valid until the next call.
  std::span<const double> inputs_at(double t_s) {
    if (du_.empty()) return u0_;
    for (std::size_t i = 0; i < u_t_.size(); ++i) u_t_[i] = u0_[i] + (t_s - t_hold_s_) * du_[i];
    return u_t_;
  }
  // Evaluates dx = f(t, x, u(t)) and counts it.
  void rhs(double t_s, std::span<const double> x, std::span<double> dx);
  void record_step(double h_s);

  // Event bookkeeping shared by the methods: the side of zero each
  // indicator was last seen on (+1 for g >= 0, -1 below, 0 not yet).
  std::size_t num_indicators() const { return side_.size(); }
  bool changed_side(std::size_t i, double g) const { return side_[i] != 0 && side_of(g) != side_[i]; }
  // Records the sides of g (the indicators at t), and where some changed
  // side applies the discrete update there once and counts the event.
  // Returns whether it did: then x may have changed, and g with it. At the
  // start of an advance this also catches new inputs that moved an
  // indicator across zero at the communication boundary.
  bool apply_crossings(double t_s, std::span<double> x, std::span<const double> g);
  // After each accepted step: a subsystem that needs_step_completed() is
  // asked, and an event it asks for is applied there. Returns whether one
  // was: then x may have changed.
  bool completed_step(double t_s, std::span<double> x);
  // Called after each discrete update (a method may drop cached Jacobians).
  virtual void on_discrete_update() {}

  const models::Subsystem& system_;
  SolverSettings settings_;
  SolverStats stats_;

 private:
  static signed char side_of(double g) { return g >= 0.0 ? 1 : -1; }
  // An event the subsystem scheduled (time or step): discrete_update with
  // nothing crossed, then the indicators' sides taken afresh, so that what
  // the event moved is not seen as a crossing.
  void apply_scheduled_event(double t_s, std::span<double> x);
  std::vector<signed char> side_;
  std::vector<models::Crossing> crossed_, none_;
  std::vector<double> g_;
  std::span<const double> u0_, du_;  // this advance's hold, from t_hold_s_
  double t_hold_s_ = 0.0;
  std::vector<double> u_t_;
  bool step_hook_;
};

// Throws std::invalid_argument for an unknown method or a bad setting,
// naming the setting.
std::unique_ptr<Integrator> make_integrator(const models::Subsystem& system,
                                            const SolverSettings& settings);

}  // namespace hilsim::solvers
