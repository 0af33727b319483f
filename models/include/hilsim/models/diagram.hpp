// A Diagram is a Subsystem made of components wired directly to each other
// (no delay): the monolithic assembly of a model, and the shape a partition
// takes when it holds several components. Its ports are the components'
// ports qualified by component name ("lag1.y"); its inputs are the
// component inputs that no internal connection feeds.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hilsim/models/subsystem.hpp"

namespace hilsim::models {

// An internal wire: output `from_output` of component `from` feeds input
// `to_input` of component `to` (indices into the component list).
struct Wire {
  std::size_t from = 0, from_output = 0, to = 0, to_input = 0;
};

class Diagram final : public Subsystem {
 public:
  // Throws std::invalid_argument for an input fed twice or an algebraic loop
  // (a cycle through components with direct feedthrough).
  Diagram(std::string name, std::vector<std::shared_ptr<const Subsystem>> parts,
          std::vector<Wire> wires);

  std::string_view name() const override { return name_; }
  std::span<const Port> states() const override { return states_; }
  std::span<const Port> inputs() const override { return inputs_; }
  std::span<const Port> outputs() const override { return outputs_; }
  std::size_t num_event_indicators() const override { return num_g_; }
  bool has_direct_feedthrough() const override { return feedthrough_; }

  void initial_state(std::span<double> x) const override;
  void derivatives(double t_s, std::span<const double> x,
                   std::span<const double> u,
                   std::span<double> dx) const override;
  void outputs(double t_s, std::span<const double> x,
               std::span<const double> u,
               std::span<double> y) const override;
  void event_indicators(double t_s, std::span<const double> x,
                        std::span<const double> u,
                        std::span<double> g) const override;
  void discrete_update(double t_s, std::span<double> x,
                       std::span<const double> u,
                       std::span<const Crossing> crossed) const override;
  EventKind event_kind(std::size_t indicator, Crossing direction) const override;
  double next_time_event_s() const override;
  bool needs_step_completed() const override { return needs_step_completed_; }
  bool step_completed(double t_s, std::span<const double> x, std::span<const double> u) const override;
  const char* failure() const override;
  bool terminate_requested() const override;
  void parts(std::vector<const Subsystem*>& out) const override;

 private:
  struct Part {
    std::shared_ptr<const Subsystem> system;
    std::size_t x0, u0, y0, g0;  // offsets into x, the input scratch, y, g
    std::size_t nx, nu, ny, ng;  // its sizes, kept: the hot loops must not ask virtually
    bool feeds_wire = false;     // its outputs are needed inside the diagram
    // Its inputs are all computed before its turn in order_, so outputs and
    // derivatives can come from one outputs_and_derivatives() call.
    bool one_call = false;
    bool needs_step_completed = false;
    // Its inputs' copies in wired_ and fed_ ([begin, end) of each).
    std::size_t wired_begin = 0, wired_end = 0, fed_begin = 0, fed_end = 0;
  };
  // One input copied into the input scratch: from an internal output (y
  // scratch index) or from a diagram input, resolved once at construction.
  struct Copy {
    std::uint32_t to, from;
  };

  // Evaluates component outputs in feedthrough order into y_scratch_ (all
  // of them, or only those that feed a wire) and gathers every component
  // input into u_scratch_. Given dx, a part marked one_call also writes its
  // derivatives there in the same call.
  void evaluate_signals(double t_s, std::span<const double> x, std::span<const double> u,
                        bool all_outputs, std::span<double> dx = {}) const;
  std::span<const double> part_x(const Part& p, std::span<const double> x) const;
  std::span<const double> part_u(const Part& p) const;
  void gather_inputs(const Part& p, std::span<const double> u) const;

  std::string name_;
  std::vector<Part> parts_;
  std::vector<std::size_t> order_;    // evaluation order of parts_
  std::vector<Copy> wired_, fed_;      // every component input: from a wire, from a diagram input
  std::vector<Port> states_, inputs_, outputs_;
  std::size_t num_g_ = 0;
  bool feedthrough_ = false;
  bool needs_step_completed_ = false;
  // Scratch sized at construction; a partition is integrated by one thread.
  mutable std::vector<double> u_scratch_, y_scratch_;
  // Per part: its step_completed() asked for an event, not yet applied.
  mutable std::vector<char> step_event_;
};

}  // namespace hilsim::models
