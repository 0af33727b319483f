#include "hilsim/models/diagram.hpp"

#include <algorithm>
#include <stdexcept>

namespace hilsim::models {

namespace {
std::string qualified(const Subsystem& s, const Port& p) {
  return std::string(s.name()) + "." + p.name;
}

// The port under its qualified name, everything else kept.
Port qualified_port(const Subsystem& s, const Port& p) {
  Port q = p;
  q.name = qualified(s, p);
  if (!p.integral.empty()) q.integral = std::string(s.name()) + "." + p.integral;
  return q;
}
}  // namespace

Diagram::Diagram(std::string name,
                 std::vector<std::shared_ptr<const Subsystem>> parts,
                 std::vector<Wire> wires)
    : name_(std::move(name)) {
  std::size_t nx = 0, nu = 0, ny = 0;
  for (auto& s : parts) {
    parts_.push_back(Part{s, nx, nu, ny, num_g_, s->num_states(), s->num_inputs(), s->num_outputs(),
                          s->num_event_indicators()});
    parts_.back().needs_step_completed = s->needs_step_completed();
    needs_step_completed_ = needs_step_completed_ || s->needs_step_completed();
    nx += s->num_states();
    nu += s->num_inputs();
    ny += s->num_outputs();
    num_g_ += s->num_event_indicators();
    for (const Port& p : s->states()) states_.push_back(qualified_port(*s, p));
    for (const Port& p : s->outputs()) outputs_.push_back(qualified_port(*s, p));
  }

  // Resolve every component input: a wire, else a new diagram input.
  constexpr std::size_t unset = static_cast<std::size_t>(-1);
  std::vector<std::size_t> fed_by(nu, unset);
  for (const Wire& w : wires) {
    if (w.from >= parts_.size() || w.to >= parts_.size() ||
        w.from_output >= parts_[w.from].system->num_outputs() ||
        w.to_input >= parts_[w.to].system->num_inputs()) {
      throw std::invalid_argument(name_ + ": wire refers to a port that does not exist");
    }
    std::size_t in = parts_[w.to].u0 + w.to_input;
    if (fed_by[in] != unset) {
      throw std::invalid_argument(
          name_ + ": input '" +
          qualified(*parts_[w.to].system, parts_[w.to].system->inputs()[w.to_input]) +
          "' is connected twice");
    }
    fed_by[in] = parts_[w.from].y0 + w.from_output;
  }
  for (Part& p : parts_) {
    p.wired_begin = wired_.size();
    p.fed_begin = fed_.size();
    for (std::size_t j = 0; j < p.nu; ++j) {
      const auto in = static_cast<std::uint32_t>(p.u0 + j);
      if (fed_by[in] != unset) {
        wired_.push_back({in, static_cast<std::uint32_t>(fed_by[in])});
      } else {
        fed_.push_back({in, static_cast<std::uint32_t>(inputs_.size())});
        inputs_.push_back(qualified_port(*p.system, p.system->inputs()[j]));
      }
    }
    p.wired_end = wired_.size();
    p.fed_end = fed_.size();
  }

  // Order the parts so that a part with direct feedthrough comes after the
  // parts feeding it (Kahn's algorithm on feedthrough edges only).
  std::vector<std::vector<std::size_t>> after(parts_.size());
  std::vector<std::size_t> pending(parts_.size(), 0);
  for (const Wire& w : wires) {
    if (parts_[w.to].system->has_direct_feedthrough() && w.from != w.to) {
      after[w.from].push_back(w.to);
      ++pending[w.to];
    } else if (parts_[w.to].system->has_direct_feedthrough()) {
      throw std::invalid_argument(name_ + ": algebraic loop through '" +
                                  std::string(parts_[w.to].system->name()) + "'");
    }
  }
  std::vector<std::size_t> ready;
  for (std::size_t i = 0; i < parts_.size(); ++i)
    if (pending[i] == 0) ready.push_back(i);
  while (!ready.empty()) {
    std::size_t i = ready.front();
    ready.erase(ready.begin());
    order_.push_back(i);
    for (std::size_t j : after[i])
      if (--pending[j] == 0) ready.push_back(j);
  }
  if (order_.size() != parts_.size()) {
    throw std::invalid_argument(name_ + ": algebraic loop between components with direct feedthrough");
  }

  // The diagram feeds through if any of its inputs reaches an output
  // without passing a state; conservatively: any part with feedthrough
  // that reads a diagram input.
  for (const Part& p : parts_)
    if (p.system->has_direct_feedthrough() && p.fed_end > p.fed_begin) feedthrough_ = true;
  for (const Wire& w : wires) parts_[w.from].feeds_wire = true;
  std::vector<std::size_t> rank(parts_.size());
  for (std::size_t r = 0; r < order_.size(); ++r) rank[order_[r]] = r;
  for (std::size_t i = 0; i < parts_.size(); ++i) parts_[i].one_call = parts_[i].feeds_wire;
  for (const Wire& w : wires)
    if (rank[w.from] >= rank[w.to]) parts_[w.to].one_call = false;
  u_scratch_.assign(nu, 0.0);
  y_scratch_.assign(ny, 0.0);
  step_event_.assign(parts_.size(), 0);
}

std::span<const double> Diagram::part_x(const Part& p, std::span<const double> x) const {
  return x.subspan(p.x0, p.nx);
}

std::span<const double> Diagram::part_u(const Part& p) const {
  return std::span<const double>(u_scratch_).subspan(p.u0, p.nu);
}

void Diagram::gather_inputs(const Part& p, std::span<const double> u) const {
  for (std::size_t i = p.wired_begin; i < p.wired_end; ++i) u_scratch_[wired_[i].to] = y_scratch_[wired_[i].from];
  for (std::size_t i = p.fed_begin; i < p.fed_end; ++i) u_scratch_[fed_[i].to] = u[fed_[i].from];
}

void Diagram::evaluate_signals(double t_s, std::span<const double> x, std::span<const double> u,
                               bool all_outputs, std::span<double> dx) const {
  for (std::size_t i : order_) {
    const Part& p = parts_[i];
    if (!all_outputs && !p.feeds_wire) continue;
    // Parts without feedthrough ignore their inputs in outputs(), so the
    // inputs gathered here may still be stale: they are gathered again below.
    gather_inputs(p, u);
    auto y = std::span<double>(y_scratch_).subspan(p.y0, p.ny);
    if (!dx.empty() && p.one_call) {
      p.system->outputs_and_derivatives(t_s, part_x(p, x), part_u(p), y, dx.subspan(p.x0, p.nx));
    } else {
      p.system->outputs(t_s, part_x(p, x), part_u(p), y);
    }
  }
  // A one_call part's inputs were all final when it was gathered above.
  for (const Part& p : parts_)
    if (!p.one_call) gather_inputs(p, u);
}

void Diagram::initial_state(std::span<double> x) const {
  for (const Part& p : parts_)
    p.system->initial_state(x.subspan(p.x0, p.nx));
}

void Diagram::derivatives(double t_s, std::span<const double> x,
                          std::span<const double> u, std::span<double> dx) const {
  // The outputs that feed wires, with the derivatives in the same call
  // where a part's inputs are already known; then every other part's
  // derivatives, all signals known.
  evaluate_signals(t_s, x, u, false, dx);
  for (const Part& p : parts_)
    if (!p.one_call) p.system->derivatives(t_s, part_x(p, x), part_u(p), dx.subspan(p.x0, p.nx));
}

void Diagram::outputs(double t_s, std::span<const double> x,
                      std::span<const double> u, std::span<double> y) const {
  evaluate_signals(t_s, x, u, true);
  std::copy(y_scratch_.begin(), y_scratch_.end(), y.begin());
}

void Diagram::event_indicators(double t_s, std::span<const double> x,
                               std::span<const double> u, std::span<double> g) const {
  if (num_g_ == 0) return;
  evaluate_signals(t_s, x, u, false);
  for (const Part& p : parts_)
    p.system->event_indicators(t_s, part_x(p, x), part_u(p),
                               g.subspan(p.g0, p.ng));
}

void Diagram::discrete_update(double t_s, std::span<double> x,
                              std::span<const double> u,
                              std::span<const Crossing> crossed) const {
  evaluate_signals(t_s, x, u, false);
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const Part& p = parts_[i];
    auto mine = crossed.subspan(p.g0, p.ng);
    // A part's own events: its time event is due, or its step asked for one.
    const bool own = step_event_[i] || p.system->next_time_event_s() <= t_s;
    if (own || std::any_of(mine.begin(), mine.end(), [](Crossing c) { return c != Crossing::none; }))
      p.system->discrete_update(t_s, x.subspan(p.x0, p.nx), part_u(p), mine);
    step_event_[i] = 0;
  }
}

EventKind Diagram::event_kind(std::size_t indicator, Crossing direction) const {
  for (const Part& p : parts_)
    if (indicator < p.g0 + p.ng) return p.system->event_kind(indicator - p.g0, direction);
  throw std::out_of_range(name_ + ": no event indicator " + std::to_string(indicator));
}

double Diagram::next_time_event_s() const {
  double t = kNoEvent;
  for (const Part& p : parts_) t = std::min(t, p.system->next_time_event_s());
  return t;
}

bool Diagram::step_completed(double t_s, std::span<const double> x, std::span<const double> u) const {
  if (!needs_step_completed_) return false;
  evaluate_signals(t_s, x, u, false);
  bool any = false;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const Part& p = parts_[i];
    if (p.needs_step_completed && p.system->step_completed(t_s, part_x(p, x), part_u(p))) step_event_[i] = 1, any = true;
  }
  return any;
}

const char* Diagram::failure() const {
  for (const Part& p : parts_)
    if (const char* why = p.system->failure()) return why;
  return nullptr;
}

void Diagram::parts(std::vector<const Subsystem*>& out) const {
  for (const Part& p : parts_) p.system->parts(out);
}

bool Diagram::terminate_requested() const {
  return std::any_of(parts_.begin(), parts_.end(), [](const Part& p) { return p.system->terminate_requested(); });
}

}  // namespace hilsim::models
