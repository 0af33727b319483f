// Linearly implicit (Rosenbrock-Euler) method for stiff partitions that
// must keep a bounded cost per step in real time:
//   (I - h J) k = f(t, x),  x1 = x + h k,
// one linear solve per step and no Newton iteration. J is a forward-
// difference Jacobian (FiniteDifferenceJacobian: grouped columns unless
// settings say dense) kept for `jacobian_refresh` steps and dropped after
// every discrete update; W = I - h J is LU-factored (Eigen, partial
// pivoting) when J or h changes. All storage is sized at construction.
#pragma once

#include <Eigen/Dense>

#include "hilsim/solvers/fixed_step.hpp"

namespace hilsim::solvers {

class LinearlyImplicitEuler final : public FixedStepIntegrator {
 public:
  LinearlyImplicitEuler(const models::Subsystem& system, SolverSettings settings);

 private:
  void do_step(double t_s, double h_s, std::span<double> x) override;
  void on_discrete_update() override { steps_since_jacobian_ = settings_.jacobian_refresh; }
  // J = df/dx at (t, x) by forward differences; leaves f(t, x) in f_.
  void jacobian(double t_s, std::span<const double> x);

  Eigen::MatrixXd J_, W_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  FiniteDifferenceJacobian differences_;
  Eigen::VectorXd f_, k_;
  long steps_since_jacobian_;
  double h_factored_ = -1.0;
};

}  // namespace hilsim::solvers
