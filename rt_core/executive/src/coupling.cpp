#include "hilsim/executive/coupling.hpp"

#include <algorithm>
#include <climits>
#include <cmath>

#include <stdexcept>

#include "hilsim/executive/cpu_relax.hpp"

namespace hilsim::executive {

namespace {

// Waits until `value` reaches `target`, or `abort` is set (false).
bool wait_for(const std::atomic<std::int64_t>& value, std::int64_t target,
              const std::atomic<bool>* abort) {
  bool reached = false;
  spin_then_yield_until([&] {
    reached = value.load(std::memory_order_acquire) >= target;
    return reached || (abort && abort->load(std::memory_order_relaxed));
  });
  return reached;
}

}  // namespace

const char* to_string(Coupling coupling) { return coupling == Coupling::strict ? "strict" : "relaxed"; }
const char* to_string(InputHold hold) { return hold == InputHold::first ? "first" : "zero"; }

CoupledSystem::CoupledSystem(models::Assembly assembly,
                             std::vector<PartitionSetup> order, Coupling coupling,
                             double communication_step_s,
                             const std::vector<InputValue>& inputs, InputHold hold)
    : externals_(assembly.externals), coupling_(coupling), hold_(hold), h_s_(communication_step_s) {
  if (!(h_s_ > 0.0)) throw std::invalid_argument("communication step must be > 0");
  // position of each assembly partition in `order`
  std::vector<std::size_t> pos(assembly.partitions.size(), models::npos);
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::size_t a = assembly.partition_index(order[i].name);
    if (a == models::npos) throw std::invalid_argument("no partition called '" + order[i].name + "'");
    if (pos[a] != models::npos) throw std::invalid_argument("partition '" + order[i].name + "' is listed twice");
    pos[a] = i;
  }
  for (std::size_t a = 0; a < pos.size(); ++a)
    if (pos[a] == models::npos)
      throw std::invalid_argument("partition '" + assembly.partitions[a].name + "' is not listed");

  parts_.resize(order.size());
  for (std::size_t a = 0; a < assembly.partitions.size(); ++a) {
    Part& p = parts_[pos[a]];
    p.name = assembly.partitions[a].name;
    p.system = assembly.partitions[a].system;
    const models::Subsystem& s = *p.system;
    const PartitionSetup& setup = order[pos[a]];
    if (setup.solver.step_s > h_s_ * (1.0 + 1e-12))
      throw std::invalid_argument("partition '" + p.name + "': solver step is longer than the communication step");
    p.integrator = solvers::make_integrator(s, setup.solver);
    p.x.assign(s.num_states(), 0.0);
    p.u.assign(s.num_inputs(), 0.0);
    p.du.assign(s.num_inputs(), 0.0);
    p.last.assign(s.num_inputs(), 0.0);
    p.sample.assign(s.num_inputs(), 0.0);
    p.y[0].assign(s.num_outputs(), 0.0);
    p.y[1].assign(s.num_outputs(), 0.0);
    p.sources.assign(s.num_inputs(), Source{Source::external, models::npos, 0});
    s.initial_state(p.x);
  }
  consumers_.resize(parts_.size());
  published_ = std::vector<StepCounter>(parts_.size());
  gathered_ = std::vector<StepCounter>(parts_.size());
  for (const models::Link& l : assembly.links) {
    auto& c = consumers_[pos[l.from]];
    if (std::find(c.begin(), c.end(), pos[l.to]) == c.end()) c.push_back(pos[l.to]);
    bool same = coupling_ == Coupling::strict && pos[l.from] < pos[l.to];
    // A value's line is extrapolated from the instant it was taken; a mean
    // rate's is centred on the step that uses it; an output that changes
    // only at events stays held (see the header).
    const double lead = l.average ? -0.5 : same ? 0.0 : 1.0;
    const bool line = hold_ == InputHold::first && !assembly.partitions[l.from].system->outputs()[l.from_output].held;
    parts_[pos[l.to]].sources[l.to_input] = Source{same ? Source::same_step : Source::previous_step, pos[l.from],
                                                   l.from_output, l.average, line, lead};
    auto& waits = parts_[pos[l.to]].producers;
    const std::pair<std::size_t, int> wait{pos[l.from], same ? 0 : 1};
    if (std::find(waits.begin(), waits.end(), wait) == waits.end()) waits.push_back(wait);
  }
  external_values_ = std::vector<std::atomic<double>>(externals_.size());
  std::vector<bool> given(externals_.size(), false);
  for (const InputValue& v : inputs) {
    std::size_t e = 0;
    while (e < externals_.size() && externals_[e].name != v.name) ++e;
    if (e == externals_.size()) throw std::invalid_argument("'" + v.name + "' is not an external input of this model");
    external_values_[e].store(v.value);
    given[e] = true;
  }
  for (std::size_t e = 0; e < externals_.size(); ++e) {
    if (!given[e] && externals_[e].start) external_values_[e].store(*externals_[e].start);
    else if (!given[e]) throw std::invalid_argument("external input '" + externals_[e].name + "' has no value");
    parts_[pos[externals_[e].partition]].sources[externals_[e].input] =
        Source{Source::external, e, 0};
  }

  // y_{-1}: the outputs before the first step, by fixed-point iteration on
  // G(x0, u). Exact after (depth of feedthrough chains + 1) passes, so
  // (number of partitions + 1) passes always suffice without loops.
  for (std::size_t pass = 0; pass <= parts_.size(); ++pass) {
    for (Part& p : parts_) gather(p, -1);
    for (Part& p : parts_) p.system->outputs(0.0, p.x, p.u, p.y[1]);
    for (Part& p : parts_) p.y[0] = p.y[1];
  }
}

void CoupledSystem::gather(Part& p, std::int64_t k, bool take) {
  const bool two_samples = k >= 0 && p.sampled;  // what a line's slope needs
  for (std::size_t j = 0; j < p.u.size(); ++j) {
    const Source& s = p.sources[j];
    double v = 0.0;
    switch (s.kind) {
      case Source::external: v = external_values_[s.partition].load(std::memory_order_relaxed); break;
      case Source::same_step: v = parts_[s.partition].y[k & 1][s.index]; break;
      case Source::previous_step: v = parts_[s.partition].y[(k - 1) & 1][s.index]; break;
    }
    if (s.average) {
      const double rate = k < 0 ? 0.0 : (v - p.last[j]) / h_s_;
      if (take) p.last[j] = v;
      v = rate;
    }
    if (s.kind != Source::external) {
      if (s.line) p.du[j] = two_samples ? (v - p.sample[j]) / h_s_ : 0.0;
      // Sampled under either hold, so that a state saved under one serves a
      // run continued under the other.
      if (take) p.sample[j] = v;
      if (s.line) v += s.lead_steps * h_s_ * p.du[j];  // the line at t_k
    }
    p.u[j] = v;
  }
  if (take) p.sampled = true;
}

bool CoupledSystem::publish(std::size_t i, std::int64_t k, const std::atomic<bool>* abort) {
  return publish(i, k, abort, true);
}

void CoupledSystem::publish_end(std::size_t i, std::int64_t k) { publish(i, k, nullptr, false); }

bool CoupledSystem::publish(std::size_t i, std::int64_t k, const std::atomic<bool>* abort, bool take) {
  Part& p = parts_[i];
  for (const auto& [producer, lag] : p.producers)
    if (!wait_for(published_[producer].step, k - lag, abort)) return false;
  gather(p, k, take);
  gathered_[i].step.store(k, std::memory_order_release);
  // y[k & 1] still holds y_{k-2}, read by consumers up to their step k - 1.
  for (std::size_t c : consumers_[i])
    if (!wait_for(gathered_[c].step, k - 1, abort)) return false;
  p.system->outputs(model_time(k), p.x, p.u, p.y[k & 1]);
  published_[i].step.store(k, std::memory_order_release);
  return true;
}

namespace {

// The first value that is NaN or infinite, as a NonFinite of `kind`.
NonFinite first_non_finite(std::span<const double> values, NonFinite::Kind kind) {
  const auto bad = std::find_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
  if (bad == values.end()) return {};
  return {kind, static_cast<std::size_t>(bad - values.begin()), *bad};
}

constexpr solvers::StepResult kDiverged{false, 0, "the step left a value that is not finite (the integration diverged)",
                                        false};

}  // namespace

StepOutcome CoupledSystem::step(std::size_t i, std::int64_t k, const std::atomic<bool>* abort) {
  if (!publish(i, k, abort)) return {true, {}, {}};
  Part& p = parts_[i];
  if (NonFinite y = first_non_finite(p.y[k & 1], NonFinite::Kind::output); y.kind != NonFinite::Kind::none)
    return {false, kDiverged, y};
  const std::span<const double> rates = hold_ == InputHold::first ? std::span<const double>(p.du) : std::span<const double>();
  StepOutcome out{false, p.integrator->advance(model_time(k), model_time(k + 1), p.u, p.x, rates), {}};
  if (out.solver.ok) {
    out.non_finite = first_non_finite(p.x, NonFinite::Kind::state);
    if (out.non_finite.kind != NonFinite::Kind::none) out.solver = kDiverged;
  }
  return out;
}

std::vector<PartitionState> CoupledSystem::state_after(std::int64_t steps_done) const {
  std::vector<PartitionState> out;
  for (const Part& p : parts_) {
    const auto sides = p.integrator->indicator_sides();
    out.push_back({p.name, p.x, p.last, p.y[(steps_done - 1) & 1], std::vector<int>(sides.begin(), sides.end()),
                   p.sample});
  }
  return out;
}

void CoupledSystem::restore(const std::vector<PartitionState>& states, std::int64_t saved_steps, double saved_step_s) {
  const double steps_here = static_cast<double>(saved_steps) * saved_step_s / h_s_;
  const double whole = std::round(steps_here);
  if (std::abs(steps_here - whole) > 1e-9 * std::max(1.0, whole))
    throw std::invalid_argument("its end, t = " + std::to_string(static_cast<double>(saved_steps) * saved_step_s) +
                                " s, is not a whole number of this run's " + std::to_string(h_s_ * 1e6) + " us steps");
  if (states.size() != parts_.size())
    throw std::invalid_argument("it has " + std::to_string(states.size()) + " partitions, this run " +
                                std::to_string(parts_.size()));
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const PartitionState& s = states[i];
    Part& p = parts_[i];
    if (s.name != p.name) throw std::invalid_argument("its partition " + std::to_string(i) + " is '" + s.name +
                                                      "', this run's is '" + p.name + "'");
    if (s.x.size() != p.x.size() || s.last_integrals.size() != p.last.size() || s.y_last_step.size() != p.y[1].size() ||
        s.indicator_sides.size() != p.integrator->indicator_sides().size())
      throw std::invalid_argument(
          "partition '" + p.name + "' has " + std::to_string(s.x.size()) + " states, " +
          std::to_string(s.last_integrals.size()) + " inputs, " + std::to_string(s.y_last_step.size()) + " outputs and " +
          std::to_string(s.indicator_sides.size()) + " event indicators there, " + std::to_string(p.x.size()) + ", " +
          std::to_string(p.last.size()) + ", " + std::to_string(p.y[1].size()) + " and " +
          std::to_string(p.integrator->indicator_sides().size()) + " in this run (saved before a model change? "
          "tools/make_states.sh remakes the shipped states)");
    if (!s.input_samples.empty() && s.input_samples.size() != p.u.size())
      throw std::invalid_argument("partition '" + p.name + "' has " + std::to_string(s.input_samples.size()) +
                                  " input samples there, " + std::to_string(p.u.size()) + " inputs in this run");
  }
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    Part& p = parts_[i];
    p.x = states[i].x;
    p.last = states[i].last_integrals;
    p.y[1] = states[i].y_last_step;  // y_{-1}: what step 0 reads from the previous step
    const std::vector<signed char> sides(states[i].indicator_sides.begin(), states[i].indicator_sides.end());
    p.integrator->set_indicator_sides(sides);
    // Samples of another step would give the first line a wrong slope.
    p.sampled = !states[i].input_samples.empty() && saved_step_s == h_s_;
    if (p.sampled) p.sample = states[i].input_samples;
  }
  // At another step, an integral's y_{-1} (saved one old step before the
  // end) is moved to one new step before it along its last mean rate r, so
  // that steps 0 and 1 read r and then the rate over a whole new step.
  if (saved_step_s != h_s_)
    for (std::size_t i = 0; i < parts_.size(); ++i)
      for (std::size_t j = 0; j < parts_[i].sources.size(); ++j) {
        const Source& s = parts_[i].sources[j];
        if (!s.average || s.kind == Source::external) continue;
        const double y_saved = states[s.partition].y_last_step[s.index];
        const double r = (y_saved - states[i].last_integrals[j]) / saved_step_s;
        parts_[s.partition].y[1][s.index] = y_saved + r * (saved_step_s - h_s_);
        parts_[i].last[j] = parts_[s.partition].y[1][s.index] - r * h_s_;
      }
  first_step_ = static_cast<std::int64_t>(whole);
}

bool CoupledSystem::wait_all_published(std::int64_t k, const std::atomic<bool>* abort) const {
  for (const auto& p : published_)
    if (!wait_for(p.step, k, abort)) return false;
  return true;
}

std::int64_t CoupledSystem::published_step() const {
  std::int64_t k = INT64_MAX;
  for (const auto& p : published_) k = std::min(k, p.step.load(std::memory_order_acquire));
  return k;
}

std::span<const double> CoupledSystem::outputs(std::size_t i, std::int64_t k) const {
  return parts_[i].y[k & 1];
}

void CoupledSystem::set_input(std::size_t external_index, double value) {
  external_values_.at(external_index).store(value, std::memory_order_relaxed);
}

double CoupledSystem::input_value(std::size_t external_index) const {
  return external_values_.at(external_index).load(std::memory_order_relaxed);
}

}  // namespace hilsim::executive
