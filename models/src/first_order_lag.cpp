#include "hilsim/models/first_order_lag.hpp"

#include <stdexcept>

namespace hilsim::models {

FirstOrderLag::FirstOrderLag(std::string name, double tau_s, double y0)
    : name_(std::move(name)), tau_s_(tau_s), y0_(y0) {
  if (!(tau_s > 0.0)) throw std::invalid_argument("FirstOrderLag: tau_s <= 0");
}

void FirstOrderLag::initial_state(std::span<double> x) const { x[0] = y0_; }

void FirstOrderLag::derivatives(double, std::span<const double> x,
                                std::span<const double> u,
                                std::span<double> dx) const {
  dx[0] = (u[0] - x[0]) / tau_s_;
}

void FirstOrderLag::outputs(double, std::span<const double> x,
                            std::span<const double>,
                            std::span<double> y) const {
  y[0] = x[0];
}

}  // namespace hilsim::models
