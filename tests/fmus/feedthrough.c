/* Direct feedthrough from inputs of all three types: y = k*u_real + u_int +
 * (u_bool ? 1 : 0), computed from the inputs of the same call; and one state
 * x integrating u_real (dx/dt = u_real, x(0) = 0), an output too. */
#include "model.h"

typedef struct {
  double k, u_real;
  int32_t u_int;
  bool u_bool;
  double y, x, der_x;
} feedthrough;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  ((feedthrough*)m)->x = 0.0;
  return true;
}

static void calculate(void* m, double time) {
  (void)time;
  feedthrough* f = m;
  f->y = f->k * f->u_real + f->u_int + (f->u_bool ? 1.0 : 0.0);
}

static bool derivatives(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  feedthrough* f = m;
  f->der_x = f->u_real;
  return true;
}

static const hs_variable variables[] = {
    {.name = "k", .description = "gain on u_real", .type = HS_REAL, .kind = HS_PARAMETER,
     .offset = offsetof(feedthrough, k), .start = 2.0, .unit = "1"},
    {.name = "u_real", .description = "Real input", .type = HS_REAL, .kind = HS_INPUT,
     .offset = offsetof(feedthrough, u_real), .start = 0.0, .unit = "1"},
    {.name = "u_int", .description = "Integer input", .type = HS_INTEGER, .kind = HS_INPUT,
     .offset = offsetof(feedthrough, u_int), .start = 0.0},
    {.name = "u_bool", .description = "Boolean input", .type = HS_BOOLEAN, .kind = HS_INPUT,
     .offset = offsetof(feedthrough, u_bool), .start = 0.0},
    {.name = "y", .description = "k*u_real + u_int + (u_bool ? 1 : 0)", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(feedthrough, y), .unit = "1", .depends = "u_real u_int u_bool"},
    {.name = "x", .description = "integral of u_real", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(feedthrough, x), .unit = "s", .state = 1, .depends = "x"},
    {.name = "der(x)", .description = "u_real", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(feedthrough, der_x), .unit = "1", .derivative = 1, .depends = "u_real"},
};

const hs_model hs_this_model = {
    .name = "Feedthrough",
    .description = "Direct feedthrough from Real, Integer and Boolean inputs, and one integrating state",
    .token = "{hilsim-test-fmu-Feedthrough-1}",
    .stop_time = 1.0,
    .size = sizeof(feedthrough),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .calculate = calculate,
    .derivatives = derivatives,
};
