/* The FMI 2.0 model-exchange API over instance.c, for the model linked with
 * it (hs_this_model). All of an instance's memory comes from the importer's
 * allocateMemory, in fmi2Instantiate only; every message goes to its
 * logger. Co-simulation, FMU state and directional derivatives are not
 * provided: those functions return fmi2Error. (Compiled without
 * -Wunused-parameter: the standard's signatures carry what a call ignores.) */
#include <string.h>

#include "fmi2Functions.h"
#include "instance.h"

typedef struct {
  hs_instance core; /* first: an fmi2Component points to both */
  fmi2CallbackFunctions callbacks;
} fmi2_instance;

static hs_instance* core(fmi2Component c) { return c; }

static fmi2Status status(hs_status s) { return s == HS_STATUS_OK ? fmi2OK : fmi2Error; }

static void emit(hs_instance* instance, bool error, const char* category, const char* message) {
  const fmi2CallbackFunctions* f = &((fmi2_instance*)instance)->callbacks;
  if (f->logger)
    f->logger(f->componentEnvironment, instance->name, error ? fmi2Error : fmi2OK, category, "%s", message);
}

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return status(hs_set_debug_logging(core(c), __func__, loggingOn, nCategories, categories));
}

static fmi2Component refuse(const fmi2CallbackFunctions* functions, fmi2String instanceName, const char* why) {
  if (functions && functions->logger)
    functions->logger(functions->componentEnvironment, instanceName, fmi2Error, "logStatusError",
                      "fmi2Instantiate: %s", why);
  return NULL;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
  const hs_model* model = &hs_this_model;
  if (!functions || !functions->allocateMemory || !functions->freeMemory)
    return refuse(functions, instanceName, "allocateMemory and freeMemory are required");
  if (!instanceName || !*instanceName) return refuse(functions, instanceName, "the instance name is empty");
  if (fmuType != fmi2ModelExchange) return refuse(functions, instanceName, "this FMU is model exchange only");
  if (!fmuGUID || strcmp(fmuGUID, model->token) != 0)
    return refuse(functions, instanceName, "the GUID is not this FMU's (modelDescription.xml and binary differ)");
  fmi2_instance* c = functions->allocateMemory(1, sizeof *c);
  void* data = functions->allocateMemory(1, model->size);
  char* name = functions->allocateMemory(strlen(instanceName) + 1, 1);
  if (!c || !data || !name) {
    functions->freeMemory(c), functions->freeMemory(data), functions->freeMemory(name);
    return refuse(functions, instanceName, "out of memory");
  }
  strcpy(name, instanceName);
  c->callbacks = *functions;
  hs_init(&c->core, model, data, name, emit, loggingOn);
  return c;
}

void fmi2FreeInstance(fmi2Component c) {
  fmi2_instance* i = c;
  if (!i) return;
  fmi2CallbackFreeMemory release = i->callbacks.freeMemory;
  release((void*)i->core.name);
  release(i->core.data);
  release(i);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
  return status(hs_set_start_time(core(c), __func__, startTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return status(hs_enter_initialization(core(c), __func__)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return status(hs_exit_initialization(core(c), __func__)); }
fmi2Status fmi2Terminate(fmi2Component c) { return status(hs_terminate(core(c), __func__)); }
fmi2Status fmi2Reset(fmi2Component c) { return status(hs_reset(core(c), __func__)); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return status(hs_get(core(c), __func__, HS_REAL, vr, nvr, value));
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
  return status(hs_get(core(c), __func__, HS_INTEGER, vr, nvr, value));
}

/* fmi2Boolean is an int: one at a time through a bool. */
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
  for (size_t i = 0; i < nvr; ++i) {
    bool b;
    if (hs_get(core(c), __func__, HS_BOOLEAN, &vr[i], 1, &b)) return fmi2Error;
    value[i] = b ? fmi2True : fmi2False;
  }
  return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return status(hs_set(core(c), __func__, HS_REAL, vr, nvr, value));
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
  return status(hs_set(core(c), __func__, HS_INTEGER, vr, nvr, value));
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
  for (size_t i = 0; i < nvr; ++i) {
    bool b = value[i] != fmi2False;
    if (hs_set(core(c), __func__, HS_BOOLEAN, &vr[i], 1, &b)) return fmi2Error;
  }
  return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
  return status(hs_get(core(c), __func__, HS_STRING, vr, nvr, value));
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
  return status(hs_set(core(c), __func__, HS_STRING, vr, nvr, value));
}

fmi2Status fmi2EnterEventMode(fmi2Component c) { return status(hs_enter_event_mode(core(c), __func__)); }

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo* eventInfo) {
  hs_event event;
  hs_status s = hs_update_discrete_states(core(c), __func__, &event);
  eventInfo->newDiscreteStatesNeeded = fmi2False;
  eventInfo->terminateSimulation = event.terminate;
  eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
  eventInfo->valuesOfContinuousStatesChanged = event.states_changed;
  eventInfo->nextEventTimeDefined = event.next_time_defined;
  eventInfo->nextEventTime = event.next_time;
  return status(s);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) { return status(hs_enter_continuous_time(core(c), __func__)); }

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean* enterEventMode, fmi2Boolean* terminateSimulation) {
  bool event = false;
  const fmi2Status s = status(hs_completed_integrator_step(core(c), __func__, &event));
  *enterEventMode = event;
  *terminateSimulation = fmi2False;
  return s;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) { return status(hs_set_time(core(c), __func__, time)); }

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
  return status(hs_set_states(core(c), __func__, x, nx));
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
  return status(hs_get_vector(core(c), __func__, HS_DERIVATIVES, derivatives, nx));
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
  return status(hs_get_vector(core(c), __func__, HS_INDICATORS, eventIndicators, ni));
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
  return status(hs_get_vector(core(c), __func__, HS_STATES, x, nx));
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
  return status(hs_get_vector(core(c), __func__, HS_NOMINALS, x_nominal, nx));
}

/* Not provided: FMU state, directional derivatives, co-simulation. The
 * arguments are the standard's, the component always `c`. */
#define NOT_PROVIDED(name, ...) \
  fmi2Status name(__VA_ARGS__) { return status(hs_unsupported(core(c), #name)); }

NOT_PROVIDED(fmi2GetFMUstate, fmi2Component c, fmi2FMUstate* FMUstate)
NOT_PROVIDED(fmi2SetFMUstate, fmi2Component c, fmi2FMUstate FMUstate)
NOT_PROVIDED(fmi2FreeFMUstate, fmi2Component c, fmi2FMUstate* FMUstate)
NOT_PROVIDED(fmi2SerializedFMUstateSize, fmi2Component c, fmi2FMUstate FMUstate, size_t* size)
NOT_PROVIDED(fmi2SerializeFMUstate, fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
NOT_PROVIDED(fmi2DeSerializeFMUstate, fmi2Component c, const fmi2Byte serializedState[], size_t size,
             fmi2FMUstate* FMUstate)
NOT_PROVIDED(fmi2GetDirectionalDerivative, fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
             const fmi2ValueReference vKnown_ref[], size_t nKnown, const fmi2Real dvKnown[], fmi2Real dvUnknown[])
NOT_PROVIDED(fmi2SetRealInputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
             const fmi2Integer order[], const fmi2Real value[])
NOT_PROVIDED(fmi2GetRealOutputDerivatives, fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
             const fmi2Integer order[], fmi2Real value[])
NOT_PROVIDED(fmi2DoStep, fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
             fmi2Boolean noSetFMUStatePriorToCurrentPoint)
NOT_PROVIDED(fmi2CancelStep, fmi2Component c)
NOT_PROVIDED(fmi2GetStatus, fmi2Component c, const fmi2StatusKind s, fmi2Status* value)
NOT_PROVIDED(fmi2GetRealStatus, fmi2Component c, const fmi2StatusKind s, fmi2Real* value)
NOT_PROVIDED(fmi2GetIntegerStatus, fmi2Component c, const fmi2StatusKind s, fmi2Integer* value)
NOT_PROVIDED(fmi2GetBooleanStatus, fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value)
NOT_PROVIDED(fmi2GetStringStatus, fmi2Component c, const fmi2StatusKind s, fmi2String* value)
