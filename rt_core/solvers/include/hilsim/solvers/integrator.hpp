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

namespace hilsim::solvers {

struct SolverSettings {
  std::string method = "rk4";  // one of known_methods()
  double step_s = 50e-6;       // fixed-step methods: integration step
};

std::vector<std::string> known_methods();

struct SolverStats {
  std::uint64_t steps = 0;
  std::uint64_t rhs_evaluations = 0;
  std::uint64_t jacobian_evaluations = 0;
  std::uint64_t events_located = 0;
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
};

class Integrator {
 public:
  Integrator(const models::Subsystem& system, SolverSettings settings);
  virtual ~Integrator() = default;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Advances x from t_s to t_end_s with the inputs u held constant (zero-
  // order hold over a communication step). Checks sizes, counts, and
  // delegates to the method.
  StepResult advance(double t_s, double t_end_s, std::span<const double> u,
                     std::span<double> x);

  const SolverStats& stats() const { return stats_; }
  const SolverSettings& settings() const { return settings_; }
  const models::Subsystem& system() const { return system_; }

 protected:
  virtual StepResult do_advance(double t_s, double t_end_s,
                                std::span<const double> u,
                                std::span<double> x) = 0;
  // Evaluates dx = f(t, x, u) and counts it.
  void rhs(double t_s, std::span<const double> x, std::span<const double> u,
           std::span<double> dx);
  void record_step(double h_s);

  const models::Subsystem& system_;
  SolverSettings settings_;
  SolverStats stats_;
};

// Throws std::invalid_argument for an unknown method or a bad setting.
std::unique_ptr<Integrator> make_integrator(const models::Subsystem& system,
                                            const SolverSettings& settings);

}  // namespace hilsim::solvers
