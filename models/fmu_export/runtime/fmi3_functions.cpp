// The FMI 3.0 model-exchange functions of an exported FMU, over
// ExportedInstance: arguments and statuses translated, nothing decided here.
// Every function of the standard is defined (importers resolve them all);
// those for co-simulation, clocks, FMU states and derivatives say that this
// FMU does not provide them.
#include <string>
#include <vector>

#include "exported_instance.hpp"
#include "resource_path.hpp"

extern "C" {
#include "fmi3Functions.h"
}

using hilsim::fmu_export::ExportedInstance;

namespace {

struct Instance {
  std::string name;
  fmi3InstanceEnvironment environment;
  fmi3LogMessageCallback log_message;
  std::unique_ptr<ExportedInstance> instance;
};

void log(const Instance& i, int status, const char* category, const std::string& text) {
  if (i.log_message) i.log_message(i.environment, static_cast<fmi3Status>(status), category, text.c_str());
}

template <class Body>
fmi3Status call(fmi3Instance c, const char* fn, Body body) {
  if (!c) return fmi3Error;
  auto* inst = static_cast<Instance*>(c);
  try {
    return static_cast<fmi3Status>(body(*inst->instance, fn));
  } catch (const std::exception& e) {
    log(*inst, fmi3Fatal, "logStatusError", std::string(fn) + ": " + e.what());
    return fmi3Fatal;
  }
}

// Scalars only: as many values as value references.
bool scalars(fmi3Instance c, const char* fn, size_t nvr, size_t nValues) {
  if (nvr == nValues || !c) return true;  // call() refuses a null instance
  log(*static_cast<Instance*>(c), fmi3Error, "logStatusError",
      std::string(fn) + ": " + std::to_string(nValues) + " values for " + std::to_string(nvr) +
          " value references; this FMU has no arrays");
  return false;
}

}  // namespace

extern "C" {

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  (void)visible;
  const Instance bare{instanceName ? instanceName : "", instanceEnvironment, logMessage, nullptr};
  std::unique_ptr<Instance> inst;
  try {
    inst = std::make_unique<Instance>(Instance{bare.name, bare.environment, bare.log_message, nullptr});
    Instance* raw = inst.get();
    inst->instance = std::make_unique<ExportedInstance>(
        3, hilsim::fmu_export::resources_path(resourcePath), instantiationToken ? instantiationToken : "",
        [raw](int s, const char* category, const std::string& text) { log(*raw, s, category, text); });
    inst->instance->set_debug_logging(loggingOn, {});
  } catch (const std::exception& e) {
    log(bare, fmi3Error, "logStatusError", std::string("fmi3InstantiateModelExchange: ") + e.what());
    return nullptr;
  }
  return inst.release();
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                         fmi3Boolean, const fmi3ValueReference[], size_t, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback) {
  if (logMessage) logMessage(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: this FMU is for model exchange only");
  return nullptr;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback, fmi3LockPreemptionCallback,
                                               fmi3UnlockPreemptionCallback) {
  if (logMessage) logMessage(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU is for model exchange only");
  return nullptr;
}

void fmi3FreeInstance(fmi3Instance c) { delete static_cast<Instance*>(c); }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn, size_t nCategories, const fmi3String categories[]) {
  return call(c, __func__, [&](ExportedInstance& i, const char*) {
    std::vector<std::string> names;
    for (size_t k = 0; k < nCategories; ++k)
      if (categories && categories[k]) names.emplace_back(categories[k]);
    i.set_debug_logging(loggingOn, names);
    return 0;
  });
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean, fmi3Float64, fmi3Float64 startTime, fmi3Boolean,
                                       fmi3Float64) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) {
    const int s = i.setup_experiment(fn, startTime);
    return s != 0 ? s : i.enter_initialization_mode(fn);
  });
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.exit_initialization_mode(fn); });
}
fmi3Status fmi3EnterEventMode(fmi3Instance c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.enter_event_mode(fn); });
}
fmi3Status fmi3Terminate(fmi3Instance c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.terminate(fn); });
}
fmi3Status fmi3Reset(fmi3Instance c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.reset(fn); });
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[], size_t nValues) {
  if (!scalars(c, __func__, nvr, nValues)) return fmi3Error;
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_real(fn, vr, nvr, values); });
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 values[],
                          size_t nValues) {
  if (!scalars(c, __func__, nvr, nValues)) return fmi3Error;
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_real(fn, vr, nvr, values); });
}

// The types the FMU has no variables of: OK for none, Error for any.
#define HILSIM_NONE_OF(Type, ctype)                                                                                  \
  fmi3Status fmi3Get##Type(fmi3Instance c, const fmi3ValueReference[], size_t nvr, ctype[], size_t) {              \
    return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });                  \
  }                                                                                                                \
  fmi3Status fmi3Set##Type(fmi3Instance c, const fmi3ValueReference[], size_t nvr, const ctype[], size_t) {        \
    return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });                  \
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
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference[], size_t nvr, const size_t[], const fmi3Binary[],
                         size_t) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.no_variables(fn, nvr); });
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
                                    fmi3Float64* nextEventTime) {
  if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
      !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
    return fmi3Error;
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) {
    *nominalsOfContinuousStatesChanged = false;
    return i.update_discrete_states(fn, *discreteStatesNeedUpdate, *terminateSimulation,
                                    *valuesOfContinuousStatesChanged, *nextEventTimeDefined, *nextEventTime);
  });
}
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.enter_continuous_time_mode(fn); });
}
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean, fmi3Boolean* enterEventMode,
                                       fmi3Boolean* terminateSimulation) {
  if (!enterEventMode || !terminateSimulation) return fmi3Error;
  return call(c, __func__,
              [&](ExportedInstance& i, const char* fn) { return i.completed_integrator_step(fn, *enterEventMode, *terminateSimulation); });
}
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_time(fn, time); });
}
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.set_continuous_states(fn, x, n); });
}
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 derivatives[], size_t n) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_derivatives(fn, derivatives, n); });
}
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 eventIndicators[], size_t n) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_event_indicators(fn, eventIndicators, n); });
}
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_continuous_states(fn, x, n); });
}
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[], size_t n) {
  return call(c, __func__, [&](ExportedInstance& i, const char* fn) { return i.get_nominals(fn, nominals, n); });
}
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t* n) {
  if (!n) return fmi3Error;
  return call(c, __func__, [&](ExportedInstance& i, const char*) { return *n = i.num_event_indicators(), 0; });
}
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t* n) {
  if (!n) return fmi3Error;
  return call(c, __func__, [&](ExportedInstance& i, const char*) { return *n = i.num_states(), 0; });
}

// Not provided; the arguments are the standard's.
#define HILSIM_NOT_PROVIDED(name, ...)                                                                \
  fmi3Status name(fmi3Instance c, __VA_ARGS__) {                                                      \
    return call(c, #name, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); });                 \
  }
#define HILSIM_NOT_PROVIDED0(name) \
  fmi3Status name(fmi3Instance c) { return call(c, #name, [&](ExportedInstance& i, const char* fn) { return i.unsupported(fn); }); }

HILSIM_NOT_PROVIDED(fmi3GetClock, const fmi3ValueReference[], size_t, fmi3Clock[])
HILSIM_NOT_PROVIDED(fmi3SetClock, const fmi3ValueReference[], size_t, const fmi3Clock[])
HILSIM_NOT_PROVIDED(fmi3GetIntervalDecimal, const fmi3ValueReference[], size_t, fmi3Float64[], fmi3IntervalQualifier[])
HILSIM_NOT_PROVIDED(fmi3GetIntervalFraction, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[],
                    fmi3IntervalQualifier[])
HILSIM_NOT_PROVIDED(fmi3GetShiftDecimal, const fmi3ValueReference[], size_t, fmi3Float64[])
HILSIM_NOT_PROVIDED(fmi3GetShiftFraction, const fmi3ValueReference[], size_t, fmi3UInt64[], fmi3UInt64[])
HILSIM_NOT_PROVIDED(fmi3SetIntervalDecimal, const fmi3ValueReference[], size_t, const fmi3Float64[])
HILSIM_NOT_PROVIDED(fmi3SetIntervalFraction, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[])
HILSIM_NOT_PROVIDED(fmi3SetShiftDecimal, const fmi3ValueReference[], size_t, const fmi3Float64[])
HILSIM_NOT_PROVIDED(fmi3SetShiftFraction, const fmi3ValueReference[], size_t, const fmi3UInt64[], const fmi3UInt64[])
HILSIM_NOT_PROVIDED0(fmi3EvaluateDiscreteStates)
HILSIM_NOT_PROVIDED(fmi3GetNumberOfVariableDependencies, fmi3ValueReference, size_t*)
HILSIM_NOT_PROVIDED(fmi3GetVariableDependencies, fmi3ValueReference, size_t[], fmi3ValueReference[], size_t[],
                    fmi3DependencyKind[], size_t)
HILSIM_NOT_PROVIDED(fmi3GetFMUState, fmi3FMUState*)
HILSIM_NOT_PROVIDED(fmi3SetFMUState, fmi3FMUState)
HILSIM_NOT_PROVIDED(fmi3FreeFMUState, fmi3FMUState*)
HILSIM_NOT_PROVIDED(fmi3SerializedFMUStateSize, fmi3FMUState, size_t*)
HILSIM_NOT_PROVIDED(fmi3SerializeFMUState, fmi3FMUState, fmi3Byte[], size_t)
HILSIM_NOT_PROVIDED(fmi3DeserializeFMUState, const fmi3Byte[], size_t, fmi3FMUState*)
HILSIM_NOT_PROVIDED(fmi3GetDirectionalDerivative, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                    const fmi3Float64[], size_t, fmi3Float64[], size_t)
HILSIM_NOT_PROVIDED(fmi3GetAdjointDerivative, const fmi3ValueReference[], size_t, const fmi3ValueReference[], size_t,
                    const fmi3Float64[], size_t, fmi3Float64[], size_t)
HILSIM_NOT_PROVIDED0(fmi3EnterConfigurationMode)
HILSIM_NOT_PROVIDED0(fmi3ExitConfigurationMode)
HILSIM_NOT_PROVIDED0(fmi3EnterStepMode)
HILSIM_NOT_PROVIDED(fmi3GetOutputDerivatives, const fmi3ValueReference[], size_t, const fmi3Int32[], fmi3Float64[], size_t)
HILSIM_NOT_PROVIDED(fmi3DoStep, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean*, fmi3Boolean*, fmi3Boolean*,
                    fmi3Float64*)
HILSIM_NOT_PROVIDED(fmi3ActivateModelPartition, fmi3ValueReference, fmi3Float64)
#undef HILSIM_NOT_PROVIDED
#undef HILSIM_NOT_PROVIDED0

}  // extern "C"
