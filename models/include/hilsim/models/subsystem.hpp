// The subsystem contract every model part implements (think FMI 2.0 model
// exchange): sizes, named unit-carrying ports, initial state, derivatives,
// outputs, event indicators and a discrete update at an indicator crossing.
//
// Everything below except construction runs inside the real-time loop: an
// implementation must not allocate, block, lock or do I/O in it.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hilsim/models/message_log.hpp"

namespace hilsim::models {

// A named, unit-carrying signal: a state, an input or an output.
struct Port {
  std::string name;  // unique within its kind in one subsystem, e.g. "p_im"
  std::string unit;  // SI unit, e.g. "Pa", "kg/s", "1" for dimensionless
  // For a rate output (a flow, a torque): the name of the output of the same
  // subsystem that is its integral since t = 0. Across partitions the
  // exchange then passes the integral's mean rate over the communication
  // step instead of a sample of the rate, so what one partition sends the
  // other receives exactly (mass and energy are conserved under coupling).
  std::string integral = {};
  // For a state: its typical magnitude (FMI 2.0's `nominal`), which scales
  // a solver's absolute tolerance and finite-difference increments.
  double nominal = 1.0;
  // For an input: its value when a run gives it none (FMI's `start`): the
  // inputs a fault drives have one, at their healthy value, and an FMU's
  // inputs their start values; every other external input must be given a
  // value.
  std::optional<double> start = {};
  // For a state: held, i.e. constant between events (its derivative is
  // always zero) and set only by discrete_update (a sampled value, a
  // cycle's result). A variable-step solver keeps it out of what it
  // integrates, so that an event that only samples leaves its history
  // intact. For an output: it changes only at events (it copies a held
  // state, or an FMU's discrete variable); the first-order hold of the
  // exchange keeps it held instead of extrapolating its steps.
  bool held = false;
};

inline constexpr double kNoEvent = std::numeric_limits<double>::infinity();

// Direction of an event indicator's zero crossing, as seen by a solver.
enum class Crossing : signed char { none = 0, rising = 1, falling = -1 };

// What a crossing is to a variable-step solver, which keeps a history of
// the right-hand side (CVODE's Nordsieck array) that a jump invalidates:
// - restart: the right-hand side jumps there, or the update resets a state
//   it reads (injection start and end, a correlation that switches);
// - sample: the update only sets held states that no derivative reads (a
//   peak sampled, a cycle's work closed);
// - smooth: nothing to update, the right-hand side stays continuous (a
//   window whose lift curve starts with zero slope).
// A sample or smooth crossing is located and updated without a restart.
enum class EventKind : signed char { restart, sample, smooth };

class Subsystem {
 public:
  virtual ~Subsystem() = default;

  virtual std::string_view name() const = 0;
  virtual std::span<const Port> states() const = 0;
  virtual std::span<const Port> inputs() const = 0;
  virtual std::span<const Port> outputs() const = 0;
  virtual std::size_t num_event_indicators() const { return 0; }

  // True when outputs() reads u directly (direct feedthrough). A diagram
  // orders its parts by it and rejects algebraic loops.
  virtual bool has_direct_feedthrough() const = 0;

  virtual void initial_state(std::span<double> x) const = 0;
  virtual void derivatives(double t_s, std::span<const double> x,
                           std::span<const double> u,
                           std::span<double> dx) const = 0;
  virtual void outputs(double t_s, std::span<const double> x,
                       std::span<const double> u,
                       std::span<double> y) const = 0;
  // outputs() and derivatives() at the same (t, x, u) in one call: a part
  // whose two share most of their work (flows) overrides it. A Diagram
  // uses it where a part's outputs feed a wire and its inputs are known.
  virtual void outputs_and_derivatives(double t_s, std::span<const double> x,
                                       std::span<const double> u, std::span<double> y,
                                       std::span<double> dx) const {
    outputs(t_s, x, u, y);
    derivatives(t_s, x, u, dx);
  }
  virtual void event_indicators(double /*t_s*/, std::span<const double> /*x*/,
                                std::span<const double> /*u*/,
                                std::span<double> /*g*/) const {}
  // The kind of a crossing of indicator i in `direction` (never none);
  // restart unless the subsystem knows better.
  virtual EventKind event_kind(std::size_t /*indicator*/, Crossing /*direction*/) const { return EventKind::restart; }
  // Called once per located crossing; `crossed[i]` says which indicators
  // crossed and how. May change x (a reset); must not change sizes.
  virtual void discrete_update(double /*t_s*/, std::span<double> /*x*/,
                               std::span<const double> /*u*/,
                               std::span<const Crossing> /*crossed*/) const {}

  // Events a part schedules itself, besides indicator crossings (FMI's time
  // and step events). A solver stops at next_time_event_s() (+inf: none)
  // and, for a part that needs_step_completed(), asks step_completed()
  // after every accepted step; at either event it calls discrete_update()
  // with nothing crossed.
  virtual double next_time_event_s() const { return kNoEvent; }
  virtual bool needs_step_completed() const { return false; }
  virtual bool step_completed(double /*t_s*/, std::span<const double> /*x*/,
                              std::span<const double> /*u*/) const {
    return false;
  }
  // What a part's own calls reported when they could not do their work (an
  // FMU returning Error): a text that stays valid, set on the thread that
  // integrates the part, or null. The solver fails its step with it.
  virtual const char* failure() const { return nullptr; }
  // The part asks to end the run (FMI's terminateSimulation): the run ends
  // cleanly after this step.
  virtual bool terminate_requested() const { return false; }
  // The leaf parts this one is made of, appended to `out`: a Diagram's
  // components (recursively), else the part itself. Readers of the two
  // below go through them.
  virtual void parts(std::vector<const Subsystem*>& out) const { out.push_back(this); }
  // What the part says while it runs (an FMU's logger), or null: the
  // report and the LCM log read it.
  virtual const MessageLog* message_log() const { return nullptr; }
  // Lines about the part's run for the report (an FMU's allocations),
  // appended to `lines` after it. Off the real-time path.
  virtual void run_notes(std::vector<std::string>& /*lines*/) const {}

  std::size_t num_states() const { return states().size(); }
  std::size_t num_inputs() const { return inputs().size(); }
  std::size_t num_outputs() const { return outputs().size(); }
};

// Index of the port called `name`, or npos.
inline constexpr std::size_t npos = static_cast<std::size_t>(-1);
std::size_t find_port(std::span<const Port> ports, std::string_view name);

}  // namespace hilsim::models
