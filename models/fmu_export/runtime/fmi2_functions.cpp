// The FMI 2.0 model-exchange functions of an exported FMU, over
// ExportedInstance through entry_points.hpp: arguments and statuses
// translated, nothing decided here.
#include <string>

#include "entry_points.hpp"

extern "C" {
#include "fmi2Functions.h"
}

using hilsim::fmu_export::call;
using hilsim::fmu_export::ExportedInstance;
namespace fx = hilsim::fmu_export;

static_assert(fx::same_statuses(fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal));

namespace {

// FMI 2's logger takes a printf format: the text goes in with its '%' doubled.
ExportedInstance::Logger logger(const fmi2CallbackFunctions& cb, const std::string& name) {
  return [cb, name](int status, const char* category, const std::string& text) {
    if (!cb.logger) return;
    std::string escaped;
    for (char c : text) escaped += c == '%' ? std::string("%%") : std::string(1, c);
    cb.logger(cb.componentEnvironment, name.c_str(), static_cast<fmi2Status>(status), category, escaped.c_str());
  };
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
  const ExportedInstance::Logger log = logger(*functions, instanceName ? instanceName : "");
  if (fmuType != fmi2ModelExchange)
    return fx::refuse(log, __func__, std::string(fx::kModelExchangeOnly) + " (fmi2CoSimulation asked)");
  return fx::instantiate(2, __func__, log, fmuResourceLocation, fmuGUID, loggingOn);
}

void fmi2FreeInstance(fmi2Component c) { fx::free_instance(c); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return call<fmi2Status>(c, __func__, fx::debug_logging, loggingOn, nCategories, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real, fmi2Real startTime, fmi2Boolean, fmi2Real) {
  // Stop time and tolerance do not matter to a model-exchange FMU.
  return call<fmi2Status>(c, __func__, &ExportedInstance::setup_experiment, startTime);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::enter_initialization_mode);
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::exit_initialization_mode);
}
fmi2Status fmi2Terminate(fmi2Component c) { return call<fmi2Status>(c, __func__, &ExportedInstance::terminate); }
fmi2Status fmi2Reset(fmi2Component c) { return call<fmi2Status>(c, __func__, &ExportedInstance::reset); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::get_real, vr, nvr, value);
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::set_real, vr, nvr, value);
}
// The types the FMU has no variables of: OK for none, Error for any.
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2Integer[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2Integer[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2Boolean[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2Boolean[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, fmi2String[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t nvr, const fmi2String[]) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::enter_event_mode);
}
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* info) {
  if (!info) return fmi2Error;
  return call<fmi2Status>(c, __func__, [&](ExportedInstance& i, const char* fn) {
    bool again = false, end = false, changed = false, defined = false;
    double next = 0.0;
    const fx::Status s = i.update_discrete_states(fn, again, end, changed, defined, next);
    *info = {again, end, fmi2False, changed, defined, next};
    return s;
  });
}
fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::enter_continuous_time_mode);
}
fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean, fmi2Boolean* enterEventMode,
                                       fmi2Boolean* terminateSimulation) {
  if (!enterEventMode || !terminateSimulation) return fmi2Error;
  return call<fmi2Status>(c, __func__, [&](ExportedInstance& i, const char* fn) {
    bool event = false, end = false;
    const fx::Status s = i.completed_integrator_step(fn, event, end);
    *enterEventMode = event, *terminateSimulation = end;
    return s;
  });
}
fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::set_time, time);
}
fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::set_continuous_states, x, nx);
}
fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::get_derivatives, derivatives, nx);
}
fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::get_event_indicators, eventIndicators, ni);
}
fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::get_continuous_states, x, nx);
}
fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
  return call<fmi2Status>(c, __func__, &ExportedInstance::get_nominals, x_nominal, nx);
}

// Declared unsupported in modelDescription.xml (canGetAndSetFMUstate, providesDirectionalDerivative false).
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2GetFMUstate, fmi2FMUstate*)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2SetFMUstate, fmi2FMUstate)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2FreeFMUstate, fmi2FMUstate*)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2SerializedFMUstateSize, fmi2FMUstate, size_t*)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2SerializeFMUstate, fmi2FMUstate, fmi2Byte[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2DeSerializeFMUstate, const fmi2Byte[], size_t, fmi2FMUstate*)
HILSIM_FMI_UNSUPPORTED(fmi2Status, fmi2GetDirectionalDerivative, const fmi2ValueReference[], size_t,
                       const fmi2ValueReference[], size_t, const fmi2Real[], fmi2Real[])

}  // extern "C"
