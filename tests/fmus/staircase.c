/* Time events only: the Integer output counter and the Real output y step
 * up by 1 at t = period, 2*period, ... (nextEventTime); no continuous
 * states. An event instant within 1e-9 (relative) of the scheduled time
 * counts as that time event: importers reach it by summing steps. */
#include <math.h>

#include "model.h"

typedef struct {
  double period;
  int32_t counter;
  double y;
  double next;
} staircase;

static double tolerance(double t) { return 1e-9 * fmax(1.0, fabs(t)); }

static bool initialize(void* m, double time, const hs_log* log) {
  staircase* s = m;
  if (!(s->period > 0.0)) {
    log->error(log->instance, "Staircase: period = %g s, must be > 0", s->period);
    return false;
  }
  s->counter = (int32_t)floor((time + tolerance(time)) / s->period);
  s->y = s->counter;
  s->next = (s->counter + 1) * s->period;
  return true;
}

static void event(void* m, double time, hs_event* event) {
  staircase* s = m;
  while (time >= s->next - tolerance(s->next)) {
    s->counter += 1;
    s->y = s->counter;
    s->next = (s->counter + 1) * s->period;
  }
  event->next_time_defined = true;
  event->next_time = s->next;
}

static const hs_variable variables[] = {
    {.name = "period", .description = "time between steps", .type = HS_REAL, .kind = HS_PARAMETER,
     .offset = offsetof(staircase, period), .start = 1.0, .unit = "s"},
    {.name = "counter", .description = "steps so far, floor(time/period)", .type = HS_INTEGER, .kind = HS_OUTPUT,
     .offset = offsetof(staircase, counter), .depends = ""},
    {.name = "y", .description = "counter as a Real", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(staircase, y), .unit = "1", .discrete = true, .depends = ""},
};

const hs_model hs_this_model = {
    .name = "Staircase",
    .description = "Time events: counter and y step up by 1 every period",
    .token = "{hilsim-test-fmu-Staircase-1}",
    .stop_time = 5.5,
    .size = sizeof(staircase),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .event = event,
};
