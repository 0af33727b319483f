// The shared shape of a model component: its ports declared once, and the
// Subsystem overrides that only hand out that declaration.
//
// A component lists each kind of port (inputs, states, outputs) once, as an
// X-macro of rows `X(index, name, unit[, integral[, nominal[, start[, held]]]])`, the
// fields of a Port in order after the index the code uses (an input's sixth
// field is its start, the value it has when a run gives it none; a state's
// seventh, kHeld, marks it held):
//
//   #define HILSIM_FRICTION_OUTPUTS(X) X(y_tau_friction, "tau_friction", "N m") X(y_fmep, "fmep", "Pa")
//   class Friction final : public Component {
//     HILSIM_PORTS(Y, n_y, kOutputs, HILSIM_FRICTION_OUTPUTS);  // enum Y {y_tau_friction, y_fmep, n_y}, its table
//
// The index enum and the table come from that one list, so neither can
// drift from the other.
#pragma once

#include <cstddef>
#include <iterator>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hilsim/models/subsystem.hpp"

namespace hilsim::models {

// A Port as declared: a literal, so a component's table can be constexpr.
struct PortSpec {
  std::string_view name;
  std::string_view unit;
  std::string_view integral = {};
  double nominal = 1.0;
  std::optional<double> start = {};
  bool held = false;
};

inline constexpr bool kHeld = true;  // a state row's seventh field: see Port::held

#define HILSIM_PORT_INDEX(index, ...) index,
#define HILSIM_PORT_SPEC(index, ...) ::hilsim::models::PortSpec{__VA_ARGS__},

// In a class: `enum Enum : std::size_t { <indices of LIST>, count };` and
// `static constexpr PortSpec table[]`, its rows in the same order.
#define HILSIM_PORTS(Enum, count, table, LIST)                                \
  enum Enum : std::size_t { LIST(HILSIM_PORT_INDEX) count };                  \
  static constexpr ::hilsim::models::PortSpec table[] = {LIST(HILSIM_PORT_SPEC)}; \
  static_assert(std::size(table) == count)

// The ports of `fixed`, then those of `repeated` once per k = 1..times, each
// name suffixed `_k` (one group per cylinder: "mdot_iv_1", "Hdot_iv_1", ...).
std::vector<Port> make_ports(std::span<const PortSpec> fixed, std::span<const PortSpec> repeated = {},
                             std::size_t times = 0);

// A Subsystem whose name, port tables and number of event indicators are
// fixed at construction.
class Component : public Subsystem {
 public:
  std::string_view name() const final { return name_; }
  std::span<const Port> states() const final { return states_; }
  std::span<const Port> inputs() const final { return inputs_; }
  std::span<const Port> outputs() const final { return outputs_; }
  std::size_t num_event_indicators() const final { return event_indicators_; }

 protected:
  Component(std::string name, std::vector<Port> states, std::vector<Port> inputs, std::vector<Port> outputs,
            std::size_t event_indicators = 0)
      : name_(std::move(name)),
        states_(std::move(states)),
        inputs_(std::move(inputs)),
        outputs_(std::move(outputs)),
        event_indicators_(event_indicators) {}

 private:
  std::string name_;
  std::vector<Port> states_, inputs_, outputs_;
  std::size_t event_indicators_;
};

}  // namespace hilsim::models
