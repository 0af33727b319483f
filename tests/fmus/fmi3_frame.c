/* The FMI 3.0 model-exchange API over instance.c, for the model linked with
 * it (hs_this_model). FMI 3 gives the FMU no allocator: an instance's memory
 * is calloc'ed in fmi3InstantiateModelExchange only and freed in
 * fmi3FreeInstance; every message goes to logMessage. The model's variables
 * are scalars of any type but Clock.
 * Co-simulation, scheduled execution, FMU state, partial derivatives,
 * clocks, configuration mode and fmi3EvaluateDiscreteStates are not
 * provided: those functions return fmi3Error (the instantiate functions
 * NULL). (Compiled without -Wunused-parameter: the standard's signatures
 * carry what a call ignores.) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "instance.h"

typedef struct {
  hs_instance core; /* first: an fmi3Instance points to both */
  fmi3InstanceEnvironment environment;
  fmi3LogMessageCallback log_message;
} fmi3_instance;

static hs_instance* core(fmi3Instance instance) { return instance; }

static fmi3Status status(hs_status s) { return s == HS_STATUS_OK ? fmi3OK : fmi3Error; }

static void emit(hs_instance* instance, bool error, const char* category, const char* message) {
  fmi3_instance* i = (fmi3_instance*)instance;
  if (i->log_message) i->log_message(i->environment, error ? fmi3Error : fmi3OK, category, message);
}

/* Scalars only: one value per value reference. */
static bool scalars(fmi3Instance instance, const char* fn, size_t nValueReferences, size_t nValues) {
  if (nValues == nValueReferences) return true;
  hs_fail(core(instance), fn, "%zu values for %zu scalar variables", nValues, nValueReferences);
  return false;
}

const char* fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
  return status(hs_set_debug_logging(core(instance), __func__, loggingOn, nCategories, categories));
}

/* An instantiate function's NULL, after saying why. */
static fmi3Instance refuse(fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage, const char* fn,
                           const char* why) {
  if (logMessage) {
    char message[256];
    snprintf(message, sizeof message, "%s: %s", fn, why);
    logMessage(environment, fmi3Error, "logStatusError", message);
  }
  return NULL;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
  const hs_model* model = &hs_this_model;
  if (!instanceName || !*instanceName)
    return refuse(instanceEnvironment, logMessage, __func__, "the instance name is empty");
  if (!instantiationToken || strcmp(instantiationToken, model->token) != 0)
    return refuse(instanceEnvironment, logMessage, __func__,
                  "the instantiation token is not this FMU's (modelDescription.xml and binary differ)");
  fmi3_instance* i = calloc(1, sizeof *i);
  void* data = calloc(1, model->size);
  char* name = malloc(strlen(instanceName) + 1);
  if (!i || !data || !name) {
    free(i), free(data), free(name);
    return refuse(instanceEnvironment, logMessage, __func__, "out of memory");
  }
  strcpy(name, instanceName);
  i->environment = instanceEnvironment;
  i->log_message = logMessage;
  hs_init(&i->core, model, data, name, emit, loggingOn);
  return i;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
  return refuse(instanceEnvironment, logMessage, __func__, "this FMU is model exchange only");
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
  return refuse(instanceEnvironment, logMessage, __func__, "this FMU is model exchange only");
}

void fmi3FreeInstance(fmi3Instance instance) {
  fmi3_instance* i = instance;
  if (!i) return;
  free((void*)i->core.name);
  free(i->core.data);
  free(i);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
  if (hs_set_start_time(core(instance), __func__, startTime)) return fmi3Error;
  return status(hs_enter_initialization(core(instance), __func__));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
  return status(hs_exit_initialization(core(instance), __func__));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) { return status(hs_enter_event_mode(core(instance), __func__)); }
fmi3Status fmi3Terminate(fmi3Instance instance) { return status(hs_terminate(core(instance), __func__)); }
fmi3Status fmi3Reset(fmi3Instance instance) { return status(hs_reset(core(instance), __func__)); }

/* Every type but Binary and Clock: one value per value reference, of the type's C type (fmi3Boolean is bool,
 * fmi3String const char*). */
#define SCALARS(Type, ctype, hs_type_)                                                                             \
  fmi3Status fmi3Get##Type(fmi3Instance instance, const fmi3ValueReference valueReferences[],                     \
                           size_t nValueReferences, ctype values[], size_t nValues) {                            \
    if (!scalars(instance, __func__, nValueReferences, nValues)) return fmi3Error;                               \
    return status(hs_get(core(instance), __func__, hs_type_, valueReferences, nValueReferences, values));        \
  }                                                                                                              \
  fmi3Status fmi3Set##Type(fmi3Instance instance, const fmi3ValueReference valueReferences[],                     \
                           size_t nValueReferences, const ctype values[], size_t nValues) {                      \
    if (!scalars(instance, __func__, nValueReferences, nValues)) return fmi3Error;                               \
    return status(hs_set(core(instance), __func__, hs_type_, valueReferences, nValueReferences, values));        \
  }

SCALARS(Float64, fmi3Float64, HS_REAL)
SCALARS(Int32, fmi3Int32, HS_INTEGER)
SCALARS(Boolean, fmi3Boolean, HS_BOOLEAN)
SCALARS(String, fmi3String, HS_STRING)
SCALARS(Float32, fmi3Float32, HS_FLOAT32)
SCALARS(Int8, fmi3Int8, HS_INT8)
SCALARS(UInt8, fmi3UInt8, HS_UINT8)
SCALARS(Int16, fmi3Int16, HS_INT16)
SCALARS(UInt16, fmi3UInt16, HS_UINT16)
SCALARS(UInt32, fmi3UInt32, HS_UINT32)
SCALARS(Int64, fmi3Int64, HS_INT64)
SCALARS(UInt64, fmi3UInt64, HS_UINT64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
  if (!scalars(instance, __func__, nValueReferences, nValues)) return fmi3Error;
  return status(hs_get_binary(core(instance), __func__, valueReferences, nValueReferences, valueSizes, values));
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
  if (!scalars(instance, __func__, nValueReferences, nValues)) return fmi3Error;
  return status(hs_set_binary(core(instance), __func__, valueReferences, nValueReferences, valueSizes, values));
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate,
                                    fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
                                    fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
                                    fmi3Float64* nextEventTime) {
  hs_event event;
  hs_status s = hs_update_discrete_states(core(instance), __func__, &event);
  *discreteStatesNeedUpdate = false;
  *terminateSimulation = event.terminate;
  *nominalsOfContinuousStatesChanged = false;
  *valuesOfContinuousStatesChanged = event.states_changed;
  *nextEventTimeDefined = event.next_time_defined;
  *nextEventTime = event.next_time;
  return status(s);
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
  return status(hs_enter_continuous_time(core(instance), __func__));
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation) {
  bool event = false;
  const fmi3Status s = status(hs_completed_integrator_step(core(instance), __func__, &event));
  *enterEventMode = event;
  *terminateSimulation = false;
  return s;
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
  return status(hs_set_time(core(instance), __func__, time));
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates) {
  return status(hs_set_states(core(instance), __func__, continuousStates, nContinuousStates));
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates) {
  return status(hs_get_vector(core(instance), __func__, HS_DERIVATIVES, derivatives, nContinuousStates));
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators) {
  return status(hs_get_vector(core(instance), __func__, HS_INDICATORS, eventIndicators, nEventIndicators));
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates) {
  return status(hs_get_vector(core(instance), __func__, HS_STATES, continuousStates, nContinuousStates));
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates) {
  return status(hs_get_vector(core(instance), __func__, HS_NOMINALS, nominals, nContinuousStates));
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t* nEventIndicators) {
  if (!instance) return fmi3Error;
  *nEventIndicators = hs_count_indicators(core(instance)->model);
  return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t* nContinuousStates) {
  if (!instance) return fmi3Error;
  *nContinuousStates = hs_count_states(core(instance)->model);
  return fmi3OK;
}

/* Not provided (see the top). The arguments are the standard's, the
 * instance always `instance`. */
#define NOT_PROVIDED(name, ...) \
  fmi3Status name(__VA_ARGS__) { return status(hs_unsupported(core(instance), #name)); }

NOT_PROVIDED(fmi3GetClock, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3Clock values[])
NOT_PROVIDED(fmi3SetClock, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Clock values[])
NOT_PROVIDED(fmi3GetIntervalDecimal, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetIntervalFraction, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
             fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetShiftDecimal, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3Float64 shifts[])
NOT_PROVIDED(fmi3GetShiftFraction, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetIntervalDecimal, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Float64 intervals[])
NOT_PROVIDED(fmi3SetIntervalFraction, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetShiftDecimal, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Float64 shifts[])
NOT_PROVIDED(fmi3SetShiftFraction, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3EvaluateDiscreteStates, fmi3Instance instance)
NOT_PROVIDED(fmi3GetNumberOfVariableDependencies, fmi3Instance instance, fmi3ValueReference valueReference,
             size_t* nDependencies)
NOT_PROVIDED(fmi3GetVariableDependencies, fmi3Instance instance, fmi3ValueReference dependent,
             size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
             size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies)
NOT_PROVIDED(fmi3GetFMUState, fmi3Instance instance, fmi3FMUState* FMUState)
NOT_PROVIDED(fmi3SetFMUState, fmi3Instance instance, fmi3FMUState FMUState)
NOT_PROVIDED(fmi3FreeFMUState, fmi3Instance instance, fmi3FMUState* FMUState)
NOT_PROVIDED(fmi3SerializedFMUStateSize, fmi3Instance instance, fmi3FMUState FMUState, size_t* size)
NOT_PROVIDED(fmi3SerializeFMUState, fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
             size_t size)
NOT_PROVIDED(fmi3DeserializeFMUState, fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
             fmi3FMUState* FMUState)
NOT_PROVIDED(fmi3GetDirectionalDerivative, fmi3Instance instance, const fmi3ValueReference unknowns[],
             size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
             size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
NOT_PROVIDED(fmi3GetAdjointDerivative, fmi3Instance instance, const fmi3ValueReference unknowns[],
             size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
             size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
NOT_PROVIDED(fmi3EnterConfigurationMode, fmi3Instance instance)
NOT_PROVIDED(fmi3ExitConfigurationMode, fmi3Instance instance)
NOT_PROVIDED(fmi3EnterStepMode, fmi3Instance instance)
NOT_PROVIDED(fmi3GetOutputDerivatives, fmi3Instance instance, const fmi3ValueReference valueReferences[],
             size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
NOT_PROVIDED(fmi3DoStep, fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
             fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
             fmi3Boolean* eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
             fmi3Float64* lastSuccessfulTime)
NOT_PROVIDED(fmi3ActivateModelPartition, fmi3Instance instance, fmi3ValueReference clockReference,
             fmi3Float64 activationTime)
