// The FMI 3.0 model-exchange functions of an exported FMU, over
// ExportedInstance through entry_points.hpp: arguments and statuses
// translated, nothing decided here. Every function of the standard is
// defined (importers resolve them all); those for co-simulation, clocks,
// FMU states and derivatives say that this FMU does not provide them.
#include <string>

#include "entry_points.hpp"

extern "C" {
#include "fmi3Functions.h"
}

using hilsim::fmu_export::call;
using hilsim::fmu_export::ExportedInstance;
namespace fx = hilsim::fmu_export;

static_assert(fx::same_statuses(fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal));

namespace {

ExportedInstance::Logger logger(fmi3InstanceEnvironment environment, fmi3LogMessageCallback log_message) {
  return [environment, log_message](int status, const char* category, const std::string& text) {
    if (log_message) log_message(environment, static_cast<fmi3Status>(status), category, text.c_str());
  };
}

// Scalars only: as many values as value references.
bool scalars(fmi3Instance c, const char* fn, size_t nvr, size_t nValues) {
  if (nvr == nValues || !c) return true;  // call() refuses a null instance
  static_cast<fx::Handle*>(c)->log(fx::error, "logStatusError",
                                   std::string(fn) + ": " + std::to_string(nValues) + " values for " +
                                       std::to_string(nvr) + " value references; this FMU has no arrays");
  return false;
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  (void)instanceName, (void)visible;  // FMI 3's logger is given the environment, not the name
  return fx::instantiate(3, __func__, logger(instanceEnvironment, logMessage), resourcePath, instantiationToken,
                         loggingOn);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                         fmi3Boolean, const fmi3ValueReference[], size_t, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback) {
  return fx::refuse(logger(env, logMessage), __func__, fx::kModelExchangeOnly);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  return fx::refuse(logger(env, logMessage), __func__, fx::kModelExchangeOnly);
}

void fmi3FreeInstance(fmi3Instance c) { fx::free_instance(c); }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[]) {
  return call<fmi3Status>(c, __func__, fx::debug_logging, loggingOn, nCategories, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean,
                                       fmi3Float64) {
  return call<fmi3Status>(c, __func__, [&](ExportedInstance& i, const char* fn) {
    const fx::Status s = i.setup_experiment(fn, startTime);
    return s != fx::ok ? s : i.enter_initialization_mode(fn);
  });
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::exit_initialization_mode);
}
fmi3Status fmi3EnterEventMode(fmi3Instance c) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::enter_event_mode);
}
fmi3Status fmi3Terminate(fmi3Instance c) { return call<fmi3Status>(c, __func__, &ExportedInstance::terminate); }
fmi3Status fmi3Reset(fmi3Instance c) { return call<fmi3Status>(c, __func__, &ExportedInstance::reset); }

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[], size_t nValues) {
  if (!scalars(c, __func__, nvr, nValues)) return fmi3Error;
  return call<fmi3Status>(c, __func__, &ExportedInstance::get_real, vr, nvr, values);
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
  if (!scalars(c, __func__, nvr, nValues)) return fmi3Error;
  return call<fmi3Status>(c, __func__, &ExportedInstance::set_real, vr, nvr, values);
}

// The types the FMU has no variables of: OK for none, Error for any.
#define HILSIM_NONE_OF(Type, ctype)                                                                     \
  fmi3Status fmi3Get##Type(fmi3Instance c, const fmi3ValueReference[], size_t nvr, ctype[], size_t) {       \
    return call<fmi3Status>(c, __func__, &ExportedInstance::no_variables, nvr);                         \
  }                                                                                                     \
  fmi3Status fmi3Set##Type(fmi3Instance c, const fmi3ValueReference[], size_t nvr, const ctype[], size_t) { \
    return call<fmi3Status>(c, __func__, &ExportedInstance::no_variables, nvr);                         \
  }
HILSIM_NONE_OF(Float32, fmi3Float32)
HILSIM_NONE_OF(Int8, fmi3Int8)
HILSIM_NONE_OF(UInt8, fmi3UInt8)
HILSIM_NONE_OF(Int16, fmi3Int16)
HILSIM_NONE_OF(UInt16, fmi3UInt16)
HILSIM_NONE_OF(Int32, fmi3Int32)
HILSIM_NONE_OF(UInt32, fmi3UInt32)
HILSIM_NONE_OF(Int64, fmi3Int64)
HILSIM_NONE_OF(UInt64, fmi3UInt64)
HILSIM_NONE_OF(Boolean, fmi3Boolean)
HILSIM_NONE_OF(String, fmi3String)
#undef HILSIM_NONE_OF

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference[], size_t nvr, size_t[], fmi3Binary[], size_t) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t nvr, const size_t[], const fmi3Binary[],
                         size_t) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::no_variables, nvr);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
                                    fmi3Float64* nextEventTime) {
  if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
      !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
    return fmi3Error;
  return call<fmi3Status>(c, __func__, [&](ExportedInstance& i, const char* fn) {
    *nominalsOfContinuousStatesChanged = false;
    return i.update_discrete_states(fn, *discreteStatesNeedUpdate, *terminateSimulation,
                                    *valuesOfContinuousStatesChanged, *nextEventTimeDefined, *nextEventTime);
  });
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::enter_continuous_time_mode);
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean* enterEventMode,
                                       fmi3Boolean* terminateSimulation) {
  if (!enterEventMode || !terminateSimulation) return fmi3Error;
  return call<fmi3Status>(c, __func__, &ExportedInstance::completed_integrator_step, *enterEventMode,
                          *terminateSimulation);
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::set_time, time);
}
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::set_continuous_states, x, n);
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t n) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::get_derivatives, derivatives, n);
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t n) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::get_event_indicators, eventIndicators, n);
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::get_continuous_states, x, n);
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t n) {
  return call<fmi3Status>(c, __func__, &ExportedInstance::get_nominals, nominals, n);
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
  if (!n) return fmi3Error;
  return call<fmi3Status>(c, __func__,
                          [&](ExportedInstance& i, const char*) { return *n = i.num_event_indicators(), fx::ok; });
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
  if (!n) return fmi3Error;
  return call<fmi3Status>(c, __func__, [&](ExportedInstance& i, const char*) { return *n = i.num_states(), fx::ok; });
}

// Not provided; the arguments are the standard's.
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetClock, const fmi3ValueReference[], size_t, fmi3Clock[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetClock, const fmi3ValueReference[], size_t, const fmi3Clock[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetIntervalDecimal, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetIntervalFraction, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[],
                       fmi3IntervalQualifier[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetShiftDecimal, const fmi3ValueReference[], size_t, fmi3Float64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetShiftFraction, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetIntervalDecimal, const fmi3ValueReference[], size_t, const fmi3Float64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetIntervalFraction, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetShiftDecimal, const fmi3ValueReference[], size_t, const fmi3Float64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetShiftFraction, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[])
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3EvaluateDiscreteStates)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetNumberOfVariableDependencies, fmi3ValueReference, size_t*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetVariableDependencies, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[],
                       fmi3DependencyKind[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetFMUState, fmi3FMUState*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SetFMUState, fmi3FMUState)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3FreeFMUState, fmi3FMUState*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SerializedFMUStateSize, fmi3FMUState, size_t*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3SerializeFMUState, fmi3FMUState, fmi3Byte[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3DeserializeFMUState, const fmi3Byte[], size_t, fmi3FMUState*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetDirectionalDerivative, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                       const fmi3Float64[], size_t, fmi3Float64[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetAdjointDerivative, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                       const fmi3Float64[], size_t, fmi3Float64[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3EnterConfigurationMode)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3ExitConfigurationMode)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3EnterStepMode)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3GetOutputDerivatives, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3DoStep, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                       fmi3Float64*)
HILSIM_FMI_UNSUPPORTED(fmi3Status, fmi3ActivateModelPartition, fmi3ValueReference, fmi3Float64)

}  // extern "C"
