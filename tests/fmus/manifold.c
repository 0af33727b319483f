/* An intake manifold behind a throttle, with wastegate-controlled boost: a
 * plant of the kind a user brings to close hilsim's CAN loop with their own
 * model (the ports carry the DBC's ECU_Airpath commands and ENG_Intake
 * signals). A first-order filling model, not hilsim's engine physics:
 *   boost    = boost_max * (1 - wastegate_cmd/100)                  [Pa]
 *   p_target = (p_amb + boost) * (f_closed + (1 - f_closed) * throttle_cmd/100)
 *   dp_im/dt = (p_target - p_im) / tau,  p_im(0) = p_amb
 *   maf      = k_maf * p_im * (1 + k_cam * (cam_in_cmd - cam_ex_cmd)) (speed density)
 * Outputs: map = p_im, boost_pressure = p_amb + boost, maf. */
#include "model.h"

typedef struct {
  double p_amb, boost_max, f_closed, tau, k_maf, k_cam;
  double throttle_cmd, wastegate_cmd, cam_in_cmd, cam_ex_cmd;
  double map, boost_pressure, maf;
  double p_im, der_p_im;
} manifold;

static bool initialize(void* m, double time, const hs_log* log) {
  (void)time;
  manifold* p = m;
  if (!(p->tau > 0.0) || !(p->f_closed >= 0.0 && p->f_closed <= 1.0)) {
    log->error(log->instance, "Manifold: tau = %g s, f_closed = %g: need tau > 0, 0 <= f_closed <= 1", p->tau,
               p->f_closed);
    return false;
  }
  p->p_im = p->p_amb;
  return true;
}

static void calculate(void* m, double time) {
  (void)time;
  manifold* p = m;
  p->map = p->p_im;
  p->boost_pressure = p->p_amb + p->boost_max * (1.0 - p->wastegate_cmd / 100.0);
  p->maf = p->k_maf * p->p_im * (1.0 + p->k_cam * (p->cam_in_cmd - p->cam_ex_cmd));
}

static bool derivatives(void* m, double time, const hs_log* log) {
  (void)time, (void)log;
  manifold* p = m;
  const double boost = p->boost_max * (1.0 - p->wastegate_cmd / 100.0);
  const double target = (p->p_amb + boost) * (p->f_closed + (1.0 - p->f_closed) * p->throttle_cmd / 100.0);
  p->der_p_im = (target - p->p_im) / p->tau;
  return true;
}

#define PARAMETER(n, s, u, d) \
  {.name = #n, .description = d, .type = HS_REAL, .kind = HS_PARAMETER, .offset = offsetof(manifold, n), .start = s, .unit = u}
#define INPUT(n, s, u, d) \
  {.name = #n, .description = d, .type = HS_REAL, .kind = HS_INPUT, .offset = offsetof(manifold, n), .start = s, .unit = u}

static const hs_variable variables[] = {
    PARAMETER(p_amb, 101325.0, "Pa", "ambient pressure"),
    PARAMETER(boost_max, 80000.0, "Pa", "boost with the wastegate shut"),
    PARAMETER(f_closed, 0.25, "1", "pressure ratio with the throttle closed (idle bypass)"),
    PARAMETER(tau, 0.05, "s", "filling time constant"),
    PARAMETER(k_maf, 3e-7, NULL, "speed-density flow coefficient, kg/(s Pa)"),
    PARAMETER(k_cam, 0.002, NULL, "flow change per degree of cam overlap, 1/deg"),
    INPUT(throttle_cmd, 0.0, "%", "throttle opening"),
    INPUT(wastegate_cmd, 100.0, "%", "wastegate opening (100: open, no boost)"),
    INPUT(cam_in_cmd, 0.0, "deg", "intake cam advance"),
    INPUT(cam_ex_cmd, 0.0, "deg", "exhaust cam retard"),
    {.name = "map", .description = "manifold absolute pressure, p_im", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(manifold, map), .unit = "Pa", .depends = "p_im"},
    {.name = "boost_pressure", .description = "pressure before the throttle", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(manifold, boost_pressure), .unit = "Pa", .depends = "wastegate_cmd"},
    {.name = "maf", .description = "air mass flow into the cylinders", .type = HS_REAL, .kind = HS_OUTPUT,
     .offset = offsetof(manifold, maf), .unit = "kg/s", .depends = "p_im cam_in_cmd cam_ex_cmd"},
    {.name = "p_im", .description = "manifold pressure", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(manifold, p_im), .unit = "Pa", .state = 1},
    {.name = "der(p_im)", .description = "(p_target - p_im)/tau", .type = HS_REAL, .kind = HS_LOCAL,
     .offset = offsetof(manifold, der_p_im), .unit = "Pa/s", .derivative = 1,
     .depends = "p_im throttle_cmd wastegate_cmd"},
};

const hs_model hs_this_model = {
    .name = "Manifold",
    .description = "Intake manifold filling behind a throttle, with wastegate-controlled boost",
    .token = "{hilsim-test-fmu-Manifold-1}",
    .stop_time = 2.0,
    .size = sizeof(manifold),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .initialize = initialize,
    .calculate = calculate,
    .derivatives = derivatives,
};
