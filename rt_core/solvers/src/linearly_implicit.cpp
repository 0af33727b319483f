#include "hilsim/solvers/linearly_implicit.hpp"

#include <cmath>
#include <limits>

namespace hilsim::solvers {

LinearlyImplicitEuler::LinearlyImplicitEuler(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)),
      J_(system.num_states(), system.num_states()),
      W_(system.num_states(), system.num_states()),
      lu_(static_cast<Eigen::Index>(system.num_states())),
      f_(system.num_states()), f_plus_(system.num_states()), k_(system.num_states()),
      x_plus_(system.num_states()), nominal_(system.num_states()),
      steps_since_jacobian_(settings_.jacobian_refresh) {
  for (std::size_t i = 0; i < system.num_states(); ++i) nominal_[static_cast<Eigen::Index>(i)] = system.states()[i].nominal;
}

void LinearlyImplicitEuler::jacobian(double t_s, std::span<const double> x, std::span<const double> u) {
  const auto n = static_cast<Eigen::Index>(x.size());
  const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  rhs(t_s, x, u, {f_.data(), x.size()});
  x_plus_ = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  for (Eigen::Index j = 0; j < n; ++j) {
    // Increment scaled by the state's own size, never below its nominal's.
    const double dx = sqrt_eps * std::max(std::abs(x_plus_[j]), nominal_[j]);
    const double saved = x_plus_[j];
    x_plus_[j] = saved + dx;
    rhs(t_s, {x_plus_.data(), x.size()}, u, {f_plus_.data(), x.size()});
    J_.col(j) = (f_plus_ - f_) / (x_plus_[j] - saved);
    x_plus_[j] = saved;
  }
  ++stats_.jacobian_evaluations;
  steps_since_jacobian_ = 0;
  h_factored_ = -1.0;
}

void LinearlyImplicitEuler::do_step(double t_s, double h_s, std::span<const double> u, std::span<double> x) {
  if (steps_since_jacobian_ >= settings_.jacobian_refresh) {
    jacobian(t_s, x, u);  // also evaluates f(t, x)
  } else {
    rhs(t_s, x, u, {f_.data(), x.size()});
  }
  if (h_s != h_factored_) {
    W_.noalias() = -h_s * J_;
    W_.diagonal().array() += 1.0;
    lu_.compute(W_);
    h_factored_ = h_s;
  }
  k_ = lu_.solve(f_);
  Eigen::Map<Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())) += h_s * k_;
  ++steps_since_jacobian_;
}

}  // namespace hilsim::solvers
