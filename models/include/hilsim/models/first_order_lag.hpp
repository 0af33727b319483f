// First-order lag 1/(1 + tau*s): dx/dt = (u - x)/tau, y = x.
// The seed paper's test model (section 4.2, figures 3-4: two lags in series,
// tau = 0.5 s); also the smallest real subsystem for executive tests.
#pragma once

#include <array>

#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models {

// A lag's parameters below its name ("lag1."): X(field, key, unit, min, max, source[, default]).
#define HILSIM_LAG_PARAMETERS(X)                                                          \
  X(tau_s, "tau_s", "s", 1e-6, 1e6, "seed paper, section 4.2 (1/(1 + tau s))")           \
  X(y0, "y0", "1", -1e9, 1e9, "seed paper, section 4.2 (at rest: 0)", 0.0)
struct LagParameters {
  double tau_s, y0;
  HILSIM_PARAMETERS(HILSIM_LAG_PARAMETERS);
};

class FirstOrderLag final : public Subsystem {
 public:
  FirstOrderLag(std::string name, double tau_s, double y0);

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return states_; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  bool has_direct_feedthrough() const override { return false; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x,
                   std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x,
               std::span<const double> u,
               std::span<double> y) const override;

  double tau_s() const { return tau_s_; }

 private:
  std::string name_;
  double tau_s_;
  double y0_;
  std::array<Port, 1> states_{Port{"x", "1"}};
  std::array<Port, 1> inputs_{Port{"u", "1"}};
  std::array<Port, 1> outputs_{Port{"y", "1"}};
};

}  // namespace hilsim::models
