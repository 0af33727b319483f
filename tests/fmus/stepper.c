/* Step events and the end of a run asked by the model: dx/dt = 1; after
 * the first completed integrator step at or past step_event_at it asks for
 * an event (completedIntegratorStep's enterEventMode), where the Integer
 * output `steps` counts it; at the time event end_at it sets
 * terminateSimulation. */
#include "model.h"

typedef struct {
  double step_event_at, end_at;
  double x, der_x;
  int32_t steps;
  bool asked;
} stepper;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  stepper* s = m;
  s->x = 0.0, s->steps = 0, s->asked = false;
  return true;
}

static bool derivatives(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  ((stepper*)m)->der_x = 1.0;
  return true;
}

static bool step(void* m, double time) {
  stepper* s = m;
  if (s->asked || time < s->step_event_at) return false;
  s->asked = true;
  return true;
}

static void event(void* m, double time, hs_event* event) {
  stepper* s = m;
  if (s->asked && s->steps == 0) s->steps = 1;  /* the step event, taken once */
  event->terminate = time >= s->end_at;
  event->next_time_defined = time < s->end_at;
  event->next_time = s->end_at;
}

static const hs_variable variables[] = {
    {.name = "step_event_at", .description = "time from which the model asks for a step event", .type = HS_REAL,
     .kind = HS_PARAMETER, .offset = offsetof(stepper, step_event_at), .start = 0.25, .unit = "s"},
    {.name = "end_at", .description = "time at which the model asks to end the run", .type = HS_REAL,
     .kind = HS_PARAMETER, .offset = offsetof(stepper, end_at), .start = 0.75, .unit = "s"},
    {.name = "x", .description = "time since start", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(stepper, x), .unit = "s", .state = 1, .depends = "x"},
    {.name = "der(x)", .description = "1", .type = HS_REAL, .kind = HS_LOCAL, .offset = offsetof(stepper, der_x),
     .unit = "1", .derivative = 1, .depends = ""},
    {.name = "steps", .description = "step events taken", .type = HS_INTEGER, .kind = HS_OUTPUT,
     .offset = offsetof(stepper, steps), .depends = ""},
};

const hs_model hs_this_model = {
    .name = "Stepper",
    .description = "dx/dt = 1; a step event from step_event_at, terminateSimulation at end_at",
    .token = "{hilsim-test-fmu-Stepper-1}",
    .stop_time = 1.0,
    .size = sizeof(stepper),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .derivatives = derivatives,
    .event = event,
    .step = step,
};
