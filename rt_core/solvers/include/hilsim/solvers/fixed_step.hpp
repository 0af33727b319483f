// Fixed-step methods: the communication step is cut into equal steps no
// longer than settings.step_s, so the cost per communication step is known
// in advance.
//
// Events: after each step the event indicators are compared with the side
// of zero each was last on. A step in which some changed side is redone up
// to the earliest crossing, located by linear interpolation of g over the
// step (Illinois regula falsi, a few redone steps at most), the discrete update is
// applied there once, and the rest of the step
// follows. So each event costs one extra step, and events mean the same as
// under a root-finding variable-step solver.
#pragma once

#include "hilsim/solvers/integrator.hpp"

namespace hilsim::solvers {

class FixedStepIntegrator : public Integrator {
 public:
  FixedStepIntegrator(const models::Subsystem& system, SolverSettings settings);

 protected:
  StepResult do_advance(double t_s, double t_end_s, std::span<double> x) final;
  // One step of length h_s from t_s, in place.
  virtual void do_step(double t_s, double h_s, std::span<double> x) = 0;

 private:
  std::vector<double> g_start_, g_end_, x_start_;
};

// x1 = x0 + h f(t0, x0)
class ExplicitEuler final : public FixedStepIntegrator {
 public:
  ExplicitEuler(const models::Subsystem& system, SolverSettings settings);

 private:
  void do_step(double t_s, double h_s, std::span<double> x) override;
  std::vector<double> k_;
};

// The classical fourth-order Runge-Kutta method.
class RungeKutta4 final : public FixedStepIntegrator {
 public:
  RungeKutta4(const models::Subsystem& system, SolverSettings settings);

 private:
  void do_step(double t_s, double h_s, std::span<double> x) override;
  std::vector<double> k1_, k2_, k3_, k4_, xs_;
};

}  // namespace hilsim::solvers
