// SUNDIALS CVODE (6.4) as a partition's integrator: variable step and
// order, BDF with Newton iteration for stiff partitions (its linear solver
// KLU on the Jacobian's pattern, or SUNDIALS' dense LU), Adams with
// fixed-point iteration for non-stiff ones.
//
// - CVODE integrates the states that are not held (Port::held) in its own
//   vector; the held ones stay in the partition's state, where an update
//   that only samples sets them without touching CVODE's history.
// - Root finding (CVodeRootInit) on the subsystem's event indicators: at a
//   root the discrete update is applied, and CVODE re-initialised there if
//   the crossing is a restart one (models::EventKind) or the update moved
//   an integrated state; so it is after a time or step event the subsystem
//   scheduled.
// - Each communication step ends exactly at its boundary (CVodeSetStopTime);
//   a step whose inputs start elsewhere than the last ended (beyond
//   input_restart_threshold) re-initialises too: the right-hand side jumps
//   there (by the step of a zero-order hold; under a first-order hold by
//   the much smaller gap between two lines).
// - BDF's Jacobian is differenced by FiniteDifferenceJacobian (grouped
//   columns) and the last one taken again at a restart while younger than
//   jacobian_max_age steps.
// - One internal step per CVode call (CV_ONE_STEP), so every step size is
//   recorded and settings.max_steps bounds the work per communication step.
// - All SUNDIALS memory is created at construction, but for KLU's analysis
//   and the sparse matrix, sized again when the Jacobian's pattern grows;
//   CVODE's own error messages are kept in a fixed buffer, never printed.
#pragma once

#include <memory>

#include "hilsim/solvers/integrator.hpp"

namespace hilsim::solvers {

class CvodeIntegrator final : public Integrator {
 public:
  enum class Method { bdf, adams };
  CvodeIntegrator(const models::Subsystem& system, SolverSettings settings, Method method);
  ~CvodeIntegrator() override;

 private:
  StepResult do_advance(double t_s, double t_end_s, std::span<double> x) override;
  void on_discrete_update() override { reinit_pending_ = true; }
  struct Sundials;
  bool reinit_pending_ = false;  // an event changed x since the last re-initialisation
  std::unique_ptr<Sundials> s_;
};

}  // namespace hilsim::solvers
