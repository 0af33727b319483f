// FMI 2.0 model exchange: its functions as fmi_instance.hpp's Api.
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "fmi_instance.hpp"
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
  char text[sizeof(models::MessageLog::Message::text)];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message ? message : "", args);
  va_end(args);
  static_cast<models::MessageLog*>(env)->record(status, category, text);
}

class Fmi2 {
 public:
  using Bool = fmi2Boolean;
  static constexpr int version = 2;

  Fmi2(const Fmu& fmu, const std::string& name, models::MessageLog& log) : f_(fmu.library().fmi2) {
    callbacks_ = {logger, allocate, release, nullptr, &log};
    const std::string resources = "file://" + fmu.folder() + "/resources";
    c_ = f_.instantiate(name.c_str(), fmi2ModelExchange, fmu.description().token.c_str(), resources.c_str(),
                        &callbacks_, fmi2False, fmi2True);
    if (!c_) throw FmuError(fmu.path() + ": fmi2Instantiate returned no instance for '" + name + "'");
  }
  ~Fmi2() { f_.free_instance(c_); }
  Fmi2(const Fmi2&) = delete;
  Fmi2& operator=(const Fmi2&) = delete;

  Call enter_initialization_mode() {
    const fmi2Status s = f_.setup_experiment(c_, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (s >= fmi2Error) return {"fmi2SetupExperiment", s};
    return {"fmi2EnterInitializationMode", f_.enter_initialization_mode(c_)};
  }
  Call exit_initialization_mode() { return {"fmi2ExitInitializationMode", f_.exit_initialization_mode(c_)}; }
  Call terminate() { return {"fmi2Terminate", f_.terminate(c_)}; }
  Call enter_event_mode() { return {"fmi2EnterEventMode", f_.enter_event_mode(c_)}; }
  Call enter_continuous_time_mode() { return {"fmi2EnterContinuousTimeMode", f_.enter_continuous_time_mode(c_)}; }
  Call update_discrete_states(bool& again, bool& end, bool& states_changed, bool& next_defined, double& next) {
    fmi2EventInfo info{};
    const fmi2Status s = f_.new_discrete_states(c_, &info);
    again = info.newDiscreteStatesNeeded, end = info.terminateSimulation;
    states_changed = info.valuesOfContinuousStatesChanged;
    next_defined = info.nextEventTimeDefined, next = info.nextEventTime;
    return {"fmi2NewDiscreteStates", s};
  }
  Call completed_step(bool& enter_event_mode, bool& terminate) {
    fmi2Boolean event = fmi2False, end = fmi2False;
    const fmi2Status s = f_.completed_integrator_step(c_, fmi2True, &event, &end);
    enter_event_mode = event, terminate = end;
    return {"fmi2CompletedIntegratorStep", s};
  }
  Call set_time(double t) { return {"fmi2SetTime", f_.set_time(c_, t)}; }
  Call set_states(std::span<const double> x) {
    return {"fmi2SetContinuousStates", f_.set_continuous_states(c_, x.data(), x.size())};
  }
  Call get_states(std::span<double> x) {
    return {"fmi2GetContinuousStates", f_.get_continuous_states(c_, x.data(), x.size())};
  }
  Call get_nominals(std::span<double> n) {
    return {"fmi2GetNominalsOfContinuousStates", f_.get_nominals(c_, n.data(), n.size())};
  }
  Call get_derivatives(std::span<double> dx) { return {"fmi2GetDerivatives", f_.get_derivatives(c_, dx.data(), dx.size())}; }
  Call get_indicators(std::span<double> g) {
    return {"fmi2GetEventIndicators", f_.get_event_indicators(c_, g.data(), g.size())};
  }
  // FMI 2's number types: Real, Integer (and Enumeration), Boolean.
  Call set(Type type, const fmi2ValueReference* vr, std::size_t n, const void* v) {
    switch (type) {
      case Type::float64: return {"fmi2SetReal", f_.set_real(c_, vr, n, static_cast<const fmi2Real*>(v))};
      case Type::int32: return {"fmi2SetInteger", f_.set_integer(c_, vr, n, static_cast<const fmi2Integer*>(v))};
      case Type::boolean: return {"fmi2SetBoolean", f_.set_boolean(c_, vr, n, static_cast<const fmi2Boolean*>(v))};
      default: return {"fmi2Set (a type FMI 2 has not)", fmi2Fatal};
    }
  }
  Call get(Type type, const fmi2ValueReference* vr, std::size_t n, void* v) {
    switch (type) {
      case Type::float64: return {"fmi2GetReal", f_.get_real(c_, vr, n, static_cast<fmi2Real*>(v))};
      case Type::int32: return {"fmi2GetInteger", f_.get_integer(c_, vr, n, static_cast<fmi2Integer*>(v))};
      case Type::boolean: return {"fmi2GetBoolean", f_.get_boolean(c_, vr, n, static_cast<fmi2Boolean*>(v))};
      default: return {"fmi2Get (a type FMI 2 has not)", fmi2Fatal};
    }
  }
  // A String: FMI 2 has no Binary.
  Call set_text(Type, const fmi2ValueReference* vr, const std::string& text) {
    const fmi2String value = text.c_str();
    return {"fmi2SetString", f_.set_string(c_, vr, 1, &value)};
  }

 private:
  const Fmi2Functions& f_;
  fmi2CallbackFunctions callbacks_{};  // FMI 2 keeps the pointer: it lives as long as the instance
  fmi2Component c_ = nullptr;
};

}  // namespace

std::uint64_t fmi2_allocations() { return g_allocations.load(std::memory_order_relaxed); }

std::unique_ptr<Instance> make_fmi2_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch) {
  return std::make_unique<FmiInstance<Fmi2>>(fmu, name, log, scratch);
}

}  // namespace hilsim::fmu
