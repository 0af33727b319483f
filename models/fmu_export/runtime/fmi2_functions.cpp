// The FMI 2.0 model-exchange functions of an exported FMU, over
// ExportedInstance: arguments and statuses translated, nothing decided here.
#include <string>
#include <vector>

#include "exported_instance.hpp"
#include "resource_path.hpp"

extern "C" {
#include "fmi2Functions.h"
}

using hilsim::fmu_export::ExportedInstance;

namespace {

struct Component {
  std::string name;
  fmi2CallbackFunctions callbacks;
  std::unique_ptr<ExportedInstance> instance;
};

// FMI 2's logger takes a printf format: the text goes in with its '%' doubled.
void log(const fmi2CallbackFunctions& cb, const std::string& name, int status, const char* category,
         const std::string& text) {
  if (!cb.logger) return;
  std::string escaped;
  for (char c : text) escaped += c == '%' ? std::string("%%") : std::string(1, c);
  cb.logger(cb.componentEnvironment, name.c_str(), static_cast<fmi2Status>(status), category, escaped.c_str());
}

fmi2Status status(int s) { return static_cast<fmi2Status>(s); }

// Calls `body` on the instance; an exception (out of memory) is Fatal, never thrown into the importer.
template <class Body>
fmi2Status call(fmi2Component c, const char* fn, Body body) {
  if (!c) return fmi2Error;
  auto* comp = static_cast<Component*>(c);
  try {
    return status(body(*comp->instance, fn));
  } catch (const std::exception& e) {
    log(comp->callbacks, comp->name, fmi2Fatal, "logStatusError", std::string(fn) + ": " + e.what());
    return fmi2Fatal;
  }
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
  (void)visible;
  if (!functions) return nullptr;
  const std::string name = instanceName ? instanceName : "";
  if (fmuType != fmi2ModelExchange) {
    log(*functions, name, fmi2Error, "logStatusError",
        "fmi2Instantiate: this FMU is for model exchange only (fmi2CoSimulation asked)");
    return nullptr;
  }
  std::unique_ptr<Component> comp;
  try {
    comp = std::make_unique<Component>(Component{name, *functions, nullptr});
    Component* raw = comp.get();
    comp->instance = std::make_unique<ExportedInstance>(
        2, hilsim::fmu_export::resources_path(fmuResourceLocation), fmuGUID ? fmuGUID : "",
        [raw](int s, const char* category, const std::string& text) { log(raw->callbacks, raw->name, s, category, text); });
    comp->instance->set_debug_logging(loggingOn, {});
  } catch (const std::exception& e) {
    log(*functions, name, fmi2Error, "logStatusError", std::string("fmi2Instantiate: ") + e.what());
    return nullptr;
  }
  return comp.release();
}

void fmi2FreeInstance(fmi2Component c) { delete static_cast<Component*>(c); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char*) {
    std::vector<std::string> names;
    for (size_t k = 0; k < nCategories; ++k)
      if (categories && categories[k]) names.emplace_back(categories[k]);
    i.set_debug_logging(loggingOn, names);
    return 0;
  });
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
  // Stop time and tolerance do not matter to a model-exchange FMU.
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.setup_experiment(fn, startTime); });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.enter_initialization_mode(fn); });
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.exit_initialization_mode(fn); });
}
fmi2Status fmi2Terminate(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.terminate(fn); });
}
fmi2Status fmi2Reset(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.reset(fn); });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_real(fn, vr, nvr, value); });
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_real(fn, vr, nvr, value); });
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2Integer[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2Integer[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2Boolean[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2Boolean[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2String[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2String[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.enter_event_mode(fn); });
}
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  if (!info) return fmi2Error;
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) {
    bool again = false, end = false, changed = false, defined = false;
    double next = 0.0;
    const int s = i.update_discrete_states(fn, again, end, changed, defined, next);
    *info = {again, end, fmi2False, changed, defined, next};
    return s;
  });
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.enter_continuous_time_mode(fn); });
}
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean* enterEventMode,
                                       fmi2Boolean* terminateSimulation) {
  if (!enterEventMode || !terminateSimulation) return fmi2Error;
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) {
    bool event = false, end = false;
    const int s = i.completed_integrator_step(fn, event, end);
    *enterEventMode = event, *terminateSimulation = end;
    return s;
  });
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_time(fn, time); });
}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_continuous_states(fn, x, nx); });
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_derivatives(fn, derivatives, nx); });
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_event_indicators(fn, eventIndicators, ni); });
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_continuous_states(fn, x, nx); });
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_nominals(fn, x_nominal, nx); });
}

// Declared unsupported in modelDescription.xml (canGetAndSetFMUstate, providesDirectionalDerivative false).
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[], size_t) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t, fmi2FMUstate*) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[],
                                        size_t, const fmi2Real[], fmi2Real[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });
}

}  // extern "C"
