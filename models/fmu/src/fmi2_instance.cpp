// FMI 2.0 model exchange behind Instance (instance.hpp).
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "instance.hpp"
#include "library.hpp"

namespace hilsim::fmu {

namespace {

// FMI 2's allocator callbacks carry no instance, so what FMI 2 FMUs ask for
// is counted for the process (fmi2_allocations()).
std::atomic<std::uint64_t> g_allocations{0};

void* allocate(size_t n, size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::calloc(n, size);
}
void release(void* p) { std::free(p); }

// The FMU's messages go into the instance's log, formatted in place.
void logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category, fmi2String message,
            ...) {
  char text[sizeof(InstanceLog::Message::text)];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  record(*static_cast<InstanceLog*>(env), status, category ? category : "", text);
}

class Fmi2Instance final : public Instance {
 public:
  Fmi2Instance(const Fmu& fmu, const std::string& name, InstanceLog& log, std::size_t scratch)
      : f_(fmu.library().fmi2), path_(fmu.path()), reals_(scratch), ints_(scratch), bools_(scratch) {
    callbacks_ = {logger, allocate, release, nullptr, &log};
    const std::string resources = "file://" + fmu.folder() + "/resources";
    c_ = f_.instantiate(name.c_str(), fmi2ModelExchange, fmu.description().token.c_str(), resources.c_str(),
                        &callbacks_, fmi2False, fmi2True);
    if (!c_) throw FmuError(fmu.path() + ": fmi2Instantiate returned no instance for '" + name + "'");
  }
  ~Fmi2Instance() override {
    if (initialized_) f_.terminate(c_);
    f_.free_instance(c_);
  }

  EventResult initialize() override {
    check(f_.setup_experiment(c_, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment");
    check(f_.enter_initialization_mode(c_), "fmi2EnterInitializationMode");
    check(f_.exit_initialization_mode(c_), "fmi2ExitInitializationMode");
    initialized_ = true;
    EventResult r;
    check(iterate(r), "fmi2NewDiscreteStates");
    if (!r.terminate) check(f_.enter_continuous_time_mode(c_), "fmi2EnterContinuousTimeMode");
    return r;
  }

  Status set_time(double t) override { return call("fmi2SetTime", f_.set_time(c_, t)); }
  Status set_states(std::span<const double> x) override {
    return call("fmi2SetContinuousStates", f_.set_continuous_states(c_, x.data(), x.size()));
  }
  Status get_states(std::span<double> x) override {
    return call("fmi2GetContinuousStates", f_.get_continuous_states(c_, x.data(), x.size()));
  }
  Status get_nominals(std::span<double> n) override {
    return call("fmi2GetNominalsOfContinuousStates", f_.get_nominals(c_, n.data(), n.size()));
  }
  Status get_derivatives(std::span<double> dx) override {
    return call("fmi2GetDerivatives", f_.get_derivatives(c_, dx.data(), dx.size()));
  }
  Status get_indicators(std::span<double> g) override {
    return call("fmi2GetEventIndicators", f_.get_event_indicators(c_, g.data(), g.size()));
  }
  Status set_values(const Refs& r, std::span<const double> v) override {
    return set_grouped(
        r, v, reals_.data(), ints_.data(), bools_.data(),
        [&] { return call("fmi2SetReal", f_.set_real(c_, r.real.data(), r.real.size(), reals_.data())); },
        [&] { return call("fmi2SetInteger", f_.set_integer(c_, r.integer.data(), r.integer.size(), ints_.data())); },
        [&] { return call("fmi2SetBoolean", f_.set_boolean(c_, r.boolean.data(), r.boolean.size(), bools_.data())); });
  }
  Status get_values(const Refs& r, std::span<double> v) override {
    return get_grouped(
        r, v, reals_.data(), ints_.data(), bools_.data(),
        [&] { return call("fmi2GetReal", f_.get_real(c_, r.real.data(), r.real.size(), reals_.data())); },
        [&] { return call("fmi2GetInteger", f_.get_integer(c_, r.integer.data(), r.integer.size(), ints_.data())); },
        [&] { return call("fmi2GetBoolean", f_.get_boolean(c_, r.boolean.data(), r.boolean.size(), bools_.data())); });
  }
  Status event(EventResult& r, const Refs* discrete, std::span<const double> values) override {
    Status s = call("fmi2EnterEventMode", f_.enter_event_mode(c_));
    if (s >= error) return s;
    if (discrete) s = std::max(s, set_values(*discrete, values));
    if (s >= error) return s;
    r = {};
    s = std::max(s, iterate(r));
    if (s >= error || r.terminate) return s;
    return std::max(s, call("fmi2EnterContinuousTimeMode", f_.enter_continuous_time_mode(c_)));
  }
  Status completed_step(bool& enter_event_mode, bool& terminate) override {
    fmi2Boolean event = fmi2False, end = fmi2False;
    const Status s = call("fmi2CompletedIntegratorStep", f_.completed_integrator_step(c_, fmi2True, &event, &end));
    enter_event_mode = event, terminate = end;
    return s;
  }

 private:
  Status iterate(EventResult& r) {
    fmi2EventInfo info{};
    info.newDiscreteStatesNeeded = fmi2True;
    Status worst = ok;
    while (info.newDiscreteStatesNeeded && !info.terminateSimulation) {
      worst = std::max(worst, call("fmi2NewDiscreteStates", f_.new_discrete_states(c_, &info)));
      if (worst >= error) return worst;
      r.states_changed = r.states_changed || info.valuesOfContinuousStatesChanged;
    }
    r.terminate = info.terminateSimulation;
    r.next_time_s = info.nextEventTimeDefined ? info.nextEventTime : models::kNoEvent;
    return worst;
  }
  Status call(const char* name, fmi2Status s) {
    last_call = name;
    return static_cast<Status>(s);
  }
  void check(int s, const std::string& what) {
    if (s >= error) throw FmuError(path_ + ": " + what + " returned " + status_name(2, s));
  }

  const Fmi2Functions& f_;
  std::string path_;
  fmi2CallbackFunctions callbacks_{};
  fmi2Component c_ = nullptr;
  bool initialized_ = false;
  std::vector<fmi2Real> reals_;
  std::vector<fmi2Integer> ints_;
  std::vector<fmi2Boolean> bools_;
};

}  // namespace

std::uint64_t fmi2_allocations() { return g_allocations.load(std::memory_order_relaxed); }

std::unique_ptr<Instance> make_fmi2_instance(const Fmu& fmu, const std::string& name, InstanceLog& log,
                                             std::size_t scratch) {
  return std::make_unique<Fmi2Instance>(fmu, name, log, scratch);
}

}  // namespace hilsim::fmu
