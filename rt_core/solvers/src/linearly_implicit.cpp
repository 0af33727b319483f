#include "hilsim/solvers/linearly_implicit.hpp"

namespace hilsim::solvers {

LinearlyImplicitEuler::LinearlyImplicitEuler(const models::Subsystem& system, SolverSettings settings)
    : FixedStepIntegrator(system, std::move(settings)),
      J_(system.num_states(), system.num_states()),
      W_(system.num_states(), system.num_states()),
      lu_(static_cast<Eigen::Index>(system.num_states())),
      differences_(system.states(), settings_.jacobian),
      f_(system.num_states()), k_(system.num_states()),
      steps_since_jacobian_(settings_.jacobian_refresh) {}

void LinearlyImplicitEuler::jacobian(double t_s, std::span<const double> x) {
  const std::span<double> f{f_.data(), x.size()};
  rhs(t_s, x, f);
  differences_.evaluate(x, f, J_.data(),
                        [&](std::span<const double> x_plus, std::span<double> f_plus) { rhs(t_s, x_plus, f_plus); });
  ++stats_.jacobian_evaluations;
  stats_.jacobian_pattern_growths = static_cast<std::uint64_t>(differences_.pattern_growths());
  steps_since_jacobian_ = 0;
  h_factored_ = -1.0;
}

void LinearlyImplicitEuler::do_step(double t_s, double h_s, std::span<double> x) {
  if (steps_since_jacobian_ >= settings_.jacobian_refresh) {
    jacobian(t_s, x);  // also evaluates f(t, x)
  } else {
    rhs(t_s, x, {f_.data(), x.size()});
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
