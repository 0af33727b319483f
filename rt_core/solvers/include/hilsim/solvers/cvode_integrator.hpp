// SUNDIALS CVODE (6.4) as a partition's integrator: variable step and
// order, BDF with Newton iteration and a dense direct linear solver for
// stiff partitions, Adams with fixed-point iteration for non-stiff ones.
//
// - The N_Vector wraps the partition's own state array; nothing is copied.
// - Root finding (CVodeRootInit) on the subsystem's event indicators: at a
//   root the discrete update is applied and CVODE is re-initialised there;
//   so it is after a time or step event the subsystem scheduled.
// - Each communication step ends exactly at its boundary (CVodeSetStopTime);
//   a step whose held inputs differ from the last re-initialises too (the
//   zero-order hold makes the right-hand side jump there).
// - One internal step per CVode call (CV_ONE_STEP), so every step size is
//   recorded and settings.max_steps bounds the work per communication step.
// - All SUNDIALS memory is created at construction; CVODE's own error
//   messages are kept in a fixed buffer, never printed.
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
  StepResult do_advance(double t_s, double t_end_s, std::span<const double> u,
                        std::span<double> x) override;
  void on_discrete_update() override { reinit_pending_ = true; }
  struct Sundials;
  bool reinit_pending_ = false;  // an event changed x since the last re-initialisation
  std::unique_ptr<Sundials> s_;
};

}  // namespace hilsim::solvers
