/* A model that fails on purpose: dx/dt = 1, and from time error_time on the
 * derivatives cannot be computed (fmi2GetDerivatives /
 * fmi3GetContinuousStateDerivatives return Error after logging why). */
#include "model.h"

typedef struct {
  double error_time;
  double x, der_x;
} error_at;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  ((error_at*)m)->x = 0.0;
  return true;
}

static bool derivatives(void* m, double time, const hs_log* log) {
  error_at* e = m;
  if (time >= e->error_time) {
    log->error(log->instance, "ErrorAt: time %.17g >= error_time %.17g: the derivatives fail on purpose", time,
               e->error_time);
    return false;
  }
  e->der_x = 1.0;
  return true;
}

static const hs_variable variables[] = {
    {.name = "error_time", .description = "time from which the derivatives fail", .type = HS_REAL,
     .kind = HS_PARAMETER, .offset = offsetof(error_at, error_time), .start = 0.5, .unit = "s"},
    {.name = "x", .description = "time since start", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(error_at, x), .unit = "s", .state = 1, .depends = "x"},
    {.name = "der(x)", .description = "1", .type = HS_REAL, .kind = HS_LOCAL, .offset = offsetof(error_at, der_x),
     .unit = "1", .derivative = 1, .depends = ""},
};

const hs_model hs_this_model = {
    .name = "ErrorAt",
    .description = "dx/dt = 1; the derivatives return Error from time error_time on",
    .token = "{hilsim-test-fmu-ErrorAt-1}",
    .stop_time = 1.0,
    .size = sizeof(error_at),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .derivatives = derivatives,
};
