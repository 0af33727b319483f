// An FMU instance behind the subsystem contract. Every call of the contract
// first gives the instance the time, states and inputs it is asked about,
// then reads what it asks for: the contract is stateless towards the
// solver, the instance is not, and this makes each call stand alone.
// Nothing here allocates or throws once the instance is made; an FMI
// status of Error or Fatal (or Discard, which a solver cannot honour at
// that call), and a value the conversion to or from a port refuses
// (value.hpp), become failure(), which fails the partition's step.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <set>

#include "hilsim/fmu/fmu.hpp"
#include "instance.hpp"

namespace hilsim::fmu {

namespace {

// FMUs that may be instantiated once per process, by model identifier and
// token (the same FMU opened twice is two Fmu objects): the first claim wins.
bool claim_process_instance(const ModelDescription& md) {
  static std::mutex mutex;
  static std::set<std::string> claimed;
  std::lock_guard<std::mutex> lock(mutex);
  return claimed.insert(md.model_identifier + "\n" + md.token).second;
}

// A variable as a port: its unit, or "1" when it declares none (hilsim's
// dimensionless), and the state's nominal.
models::Port port_of(const Variable& v) { return {v.name, v.unit.empty() ? "1" : v.unit, {}, v.nominal}; }

class FmuSubsystem final : public models::Subsystem {
 public:
  FmuSubsystem(std::shared_ptr<Fmu> fmu, const std::string& name, const InstanceOptions& options)
      : fmu_(std::move(fmu)), name_(name) {
    const ModelDescription& md = fmu_->description();
    if (md.instantiate_once_per_process && !claim_process_instance(md))
      throw FmuError(fmu_->path() + ": '" + md.model_name + "' can be instantiated only once per process "
                     "(canBeInstantiatedOnlyOncePerProcess), so '" + name + "' cannot be a second instance");
    for (std::size_t s : md.states) {
      const Variable& v = md.variables[s];
      if (const std::string why = why_no_port(v); !why.empty())
        throw FmuError(fmu_->path() + ": state '" + v.name + "' is " + why + ", so hilsim cannot integrate it");
      states_.push_back(port_of(v));
    }
    // Start values, by name, where FMI lets an importer set them, of the variable's type, within its limits.
    std::map<std::string, Value> starts;
    for (const auto& [var, text] : options.start_values)
      if (const std::string problem = read_start_value(md, var, text, starts[var]); !problem.empty())
        throw FmuError(fmu_->path() + ": " + problem);
    for (std::size_t i : md.with_causality(Causality::input)) {
      const Variable& v = md.variables[i];
      if (!why_no_port(v).empty()) continue;  // keeps its start value: a String, Binary, Clock or array
      // FMI lets discrete inputs (Integer, Boolean, ...) change in event mode only.
      (v.variability == Variability::continuous ? input_continuous_ : input_discrete_).add(v, inputs_.size());
      inputs_.push_back(port_of(v));
      // What it takes unless a run feeds it: its start value, the config's or the FMU's.
      const auto given = starts.find(v.name);
      const Value* start = given != starts.end() ? &given->second : v.start ? &*v.start : nullptr;
      if (start && !(inputs_.back().start = port_value(*start)))
        throw FmuError(fmu_->path() + ": input '" + v.name + "' starts at " + to_text(v.type, *start) +
                       ", which no double holds, as hilsim's ports carry doubles: give it a start value one holds");
    }
    for (std::size_t k = 0; k < md.outputs.size(); ++k) {
      const Variable& v = md.variables[md.outputs[k]];
      if (!why_no_port(v).empty()) continue;  // not a port (a String output, an array)
      output_refs_.add(v, outputs_.size());
      outputs_.push_back(port_of(v));
      outputs_.back().held = v.variability != Variability::continuous;  // changes only at events
      if (auto it = md.rate_integrals.find(v.name); it != md.rate_integrals.end()) outputs_.back().integral = it->second;
      feedthrough_ = feedthrough_ || md.output_feedthrough[k];
    }
    if (options.states_as_outputs)
      for (const models::Port& s : states_) {
        if (models::find_port(outputs_, s.name) != models::npos) continue;
        state_outputs_.push_back(outputs_.size());
        outputs_.push_back({s.name, s.unit});
      }
    else
      state_outputs_.clear();
    const std::size_t scratch = std::max({inputs_.size(), outputs_.size(), std::size_t{1}});
    instance_ = md.fmi_version == 2 ? make_fmi2_instance(*fmu_, name, log_, scratch)
                                    : make_fmi3_instance(*fmu_, name, log_, scratch);
    for (const auto& [var, value] : starts)
      if (const Status s = instance_->set_start(md.variables[md.find(var)], value); s >= error)
        throw FmuError(fmu_->path() + ": " + instance_->last_call + " of '" + var + "' returned " +
                       status_name(md.fmi_version, s));
    const EventResult init = instance_->initialize();
    next_event_s_ = init.next_time_s;
    terminate_ = init.terminate;
    x0_.resize(states_.size());
    if (!x0_.empty()) {
      fail_on(instance_->get_states(x0_), 0.0);
      std::vector<double> nominals(states_.size());
      fail_on(instance_->get_nominals(nominals), 0.0);
      for (std::size_t i = 0; i < states_.size(); ++i)
        if (nominals[i] > 0) states_[i].nominal = nominals[i];
    }
    if (failure_[0]) throw FmuError(fmu_->path() + ": " + failure_);
    u_last_.assign(inputs_.size(), 0.0);
    allocations_at_start_ = fmi2_allocations();
  }

  std::string_view name() const override { return name_; }
  std::span<const models::Port> states() const override { return states_; }
  std::span<const models::Port> inputs() const override { return inputs_; }
  std::span<const models::Port> outputs() const override { return outputs_; }
  std::size_t num_event_indicators() const override { return fmu_->description().event_indicators; }
  bool has_direct_feedthrough() const override { return feedthrough_; }

  void initial_state(std::span<double> x) const override { std::copy(x0_.begin(), x0_.end(), x.begin()); }

  void derivatives(double t, std::span<const double> x, std::span<const double> u, std::span<double> dx) const override {
    if (!give(t, x, u) || dx.empty()) return;
    fail_on(instance_->get_derivatives(dx), t);
  }
  void outputs(double t, std::span<const double> x, std::span<const double> u, std::span<double> y) const override {
    if (!give(t, x, u)) return;
    fail_on(instance_->get_values(output_refs_, y), t);
    for (std::size_t i = 0; i < state_outputs_.size(); ++i) y[state_outputs_[i]] = x[i];
  }
  void event_indicators(double t, std::span<const double> x, std::span<const double> u, std::span<double> g) const override {
    if (!give(t, x, u) || g.empty()) return;
    fail_on(instance_->get_indicators(g), t);
  }
  void discrete_update(double t, std::span<double> x, std::span<const double> u,
                       std::span<const models::Crossing>) const override {
    if (!give(t, x, u)) return;
    EventResult r;
    if (!fail_on(instance_->event(r), t)) return;
    next_event_s_ = r.next_time_s;
    terminate_ = terminate_ || r.terminate;
    if (r.states_changed && !x.empty()) fail_on(instance_->get_states(x), t);
  }
  double next_time_event_s() const override { return next_event_s_; }
  bool needs_step_completed() const override { return fmu_->description().needs_completed_integrator_step; }
  bool step_completed(double t, std::span<const double> x, std::span<const double> u) const override {
    if (!give(t, x, u)) return false;
    bool event = false, end = false;
    fail_on(instance_->completed_step(event, end), t);
    terminate_ = terminate_ || end;
    return event && !terminate_;
  }
  const char* failure() const override { return failure_[0] ? failure_ : nullptr; }
  const models::MessageLog* message_log() const override { return &log_; }
  void run_notes(std::vector<std::string>& lines) const override {
    // Measured where FMI lets the importer see it (FMI 2's allocator callback, for the process).
    if (fmu_->description().fmi_version == 2)
      lines.push_back(name_ + ": FMI 2 allocateMemory calls in this process: " + std::to_string(allocations_at_start_) +
                      " when it was ready to run, " + std::to_string(fmi2_allocations()) + " after the run");
  }
  bool terminate_requested() const override { return terminate_; }

 private:
  // Time, states and inputs to the instance; false once it has failed or
  // ended (it is then left alone).
  bool give(double t, std::span<const double> x, std::span<const double> u) const {
    if (failure_[0] || terminate_) return false;
    log_.set_time(t);
    if (!fail_on(instance_->set_time(t), t)) return false;
    if (!x.empty() && !fail_on(instance_->set_states(x), t)) return false;
    if (u.empty() || (inputs_given_ && std::equal(u.begin(), u.end(), u_last_.begin()))) return true;
    if (!fail_on(instance_->set_values(input_continuous_, u), t)) return false;
    bool discrete_changed = !inputs_given_;
    for (const Refs::OfType& type : input_discrete_.types)
      for (std::size_t at : type.at) discrete_changed = discrete_changed || u[at] != u_last_[at];
    std::copy(u.begin(), u.end(), u_last_.begin());
    inputs_given_ = true;
    if (discrete_changed && !input_discrete_.types.empty()) {
      // An event of its own; states it resets are not handed back here (x
      // is the solver's, read-only in this call): such an FMU needs its
      // reset on an indicator or time event.
      EventResult r;
      if (!fail_on(instance_->event(r, &input_discrete_, u), t)) return false;
      next_event_s_ = r.next_time_s;
      terminate_ = terminate_ || r.terminate;
    }
    return true;
  }
  // Records the first failure, in a buffer of its own (no allocation): the
  // value a conversion refused, else the call and its status.
  bool fail_on(Status s, double t) const {
    if (s < discard) return true;
    if (failure_[0]) return false;
    const char* model = fmu_->description().model_name.c_str();
    if (instance_->refusal[0])
      std::snprintf(failure_, sizeof failure_, "FMU '%s' (%s): %s, at t = %.9g s", name_.c_str(), model,
                    instance_->refusal, t);
    else
      std::snprintf(failure_, sizeof failure_, "FMU '%s' (%s): %s returned %s at t = %.9g s", name_.c_str(), model,
                    instance_->last_call, status_name(fmu_->description().fmi_version, s), t);
    return false;
  }

  std::shared_ptr<Fmu> fmu_;
  std::string name_;
  std::vector<models::Port> states_, inputs_, outputs_;
  std::vector<std::size_t> state_outputs_;  // outputs that are states (states_as_outputs), in state order
  Refs input_continuous_, input_discrete_, output_refs_;
  bool feedthrough_ = false;
  std::vector<double> x0_;
  mutable models::MessageLog log_;
  std::unique_ptr<Instance> instance_;
  mutable std::vector<double> u_last_;  // the inputs last given, set only when they change
  mutable bool inputs_given_ = false;
  mutable double next_event_s_ = models::kNoEvent;
  mutable bool terminate_ = false;
  mutable char failure_[400] = {};
  std::uint64_t allocations_at_start_ = 0;
};

}  // namespace

std::shared_ptr<models::Subsystem> instantiate(std::shared_ptr<Fmu> fmu, const std::string& instance,
                                               const InstanceOptions& options) {
  return std::make_shared<FmuSubsystem>(std::move(fmu), instance, options);
}

}  // namespace hilsim::fmu
