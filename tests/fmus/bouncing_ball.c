/* A ball let go at height h with speed v (their starts: exact, settable, as
 * in the FMI Reference FMUs' BouncingBall): dh/dt = v, dv/dt = -g, a state
 * event at h = 0 (indicator z = h) that reflects it, v := -e*v (h := 0 when
 * the crossing was located below the ground). A bounce that leaves it slower
 * than v_min puts it to rest: h = v = 0, zero derivatives, and a constant
 * indicator, so that no further events come (no chattering). */
#include "model.h"

typedef struct {
  double g, e, v_min;
  double h, v, der_h, der_v, z;
  bool resting;
} ball;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time;
  ball* b = m;
  if (!(b->g > 0.0 && b->e >= 0.0 && b->e <= 1.0 && b->v_min >= 0.0)) {
    log->error(log->instance, "BouncingBall: g = %g, e = %g, v_min = %g: need g > 0, 0 <= e <= 1, v_min >= 0", b->g,
               b->e, b->v_min);
    return false;
  }
  // On the ground and not thrown up: at rest from the start.
  b->resting = !(b->h > 0.0 || b->v > 0.0);
  if (b->resting) b->h = b->v = 0.0;
  return true;
}

static void calculate(void* m, double time) {
  (void)time;
  ball* b = m;
  b->z = b->resting ? 1.0 : b->h;
}

static bool derivatives(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  ball* b = m;
  b->der_h = b->v;
  b->der_v = b->resting ? 0.0 : -b->g;
  return true;
}

/* A crossing is a bounce only while falling at or below the ground: an
 * event for any other reason (an importer's spurious one) changes nothing. */
static void event(void* m, double time, hs_event* event) {
  (void)time;
  ball* b = m;
  if (b->resting || !(b->h <= 0.0 && b->v < 0.0)) return;
  b->h = 0.0;
  b->v = -b->e * b->v;
  if (b->v < b->v_min) {
    b->v = 0.0;
    b->resting = true;
  }
  event->states_changed = true;
}

static const hs_variable variables[] = {
    {.name = "g", .description = "gravity", .type = HS_REAL, .kind = HS_PARAMETER, .offset = offsetof(ball, g),
     .start = 9.81, .unit = "m/s2"},
    {.name = "e", .description = "coefficient of restitution", .type = HS_REAL, .kind = HS_PARAMETER,
     .offset = offsetof(ball, e), .start = 0.7, .unit = "1", .min = "0", .max = "1"},
    {.name = "v_min", .description = "rebound speed below which the ball rests", .type = HS_REAL,
     .kind = HS_PARAMETER, .offset = offsetof(ball, v_min), .start = 0.1, .unit = "m/s"},
    {.name = "h", .description = "height", .type = HS_REAL, .kind = HS_OUTPUT, .offset = offsetof(ball, h),
     .start = 1.0, .unit = "m", .state = 1, .exact = true, .reinit = true, .depends = "h"},
    {.name = "der(h)", .description = "vertical speed", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(ball, der_h), .unit = "m/s", .derivative = 1, .depends = "v"},
    {.name = "v", .description = "vertical speed", .type = HS_REAL, .kind = HS_OUTPUT, .offset = offsetof(ball, v),
     .start = 0.0, .unit = "m/s", .state = 2, .exact = true, .reinit = true, .depends = "v"},
    {.name = "der(v)", .description = "vertical acceleration", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(ball, der_v), .unit = "m/s2", .derivative = 2, .depends = ""},
    {.name = "z", .description = "event indicator: h, constant at rest", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(ball, z), .unit = "m", .indicator = 1, .depends = "h"},
};

const hs_model hs_this_model = {
    .name = "BouncingBall",
    .description = "A bouncing ball: state events with a reset, at rest after the last bounce",
    .token = "{hilsim-test-fmu-BouncingBall-1}",
    .stop_time = 3.0,
    .size = sizeof(ball),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .calculate = calculate,
    .derivatives = derivatives,
    .event = event,
};
