/* First-order lag 1/(1 + tau*s) with the arithmetic of the built-in
 * models/src/first_order_lag.cpp: x(0) = y0, dx/dt = (u - x)/tau, y = x.
 * Two of them in series are the built-in `two_lags` model. */
#include "model.h"

typedef struct {
  double tau, y0, u, y, x, der_x;
} lag;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time;
  lag* l = m;
  if (!(l->tau > 0.0)) {
    log->error(log->instance, "Lag: tau = %g s, must be > 0", l->tau);
    return false;
  }
  l->x = l->y0;
  return true;
}

static void calculate(void* m, double time) {
  (void)time;
  lag* l = m;
  l->y = l->x;
}

static bool derivatives(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  lag* l = m;
  l->der_x = (l->u - l->x) / l->tau;
  return true;
}

static const hs_variable variables[] = {
    {.name = "tau", .description = "time constant", .type = HS_REAL, .kind = HS_PARAMETER,
     .offset = offsetof(lag, tau), .start = 0.5, .unit = "s"},
    {.name = "y0", .description = "initial output", .type = HS_REAL, .kind = HS_PARAMETER,
     .offset = offsetof(lag, y0), .start = 0.0, .unit = "1"},
    {.name = "u", .description = "input", .type = HS_REAL, .kind = HS_INPUT, .offset = offsetof(lag, u),
     .start = 0.0, .unit = "1"},
    {.name = "y", .description = "output, y = x", .type = HS_REAL, .kind = HS_OUTPUT, .offset = offsetof(lag, y),
     .unit = "1", .depends = "x"},
    {.name = "x", .description = "state", .type = HS_REAL, .kind = HS_LOCAL, .offset = offsetof(lag, x),
     .unit = "1", .state = 1},
    {.name = "der(x)", .description = "(u - x)/tau", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(lag, der_x), .unit = "1/s", .derivative = 1, .depends = "x u"},
};

const hs_model hs_this_model = {
    .name = "Lag",
    .description = "First-order lag 1/(1 + tau*s), as hilsim's built-in FirstOrderLag",
    .token = "{hilsim-test-fmu-Lag-1}",
    .stop_time = 5.0,
    .size = sizeof(lag),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .calculate = calculate,
    .derivatives = derivatives,
};
