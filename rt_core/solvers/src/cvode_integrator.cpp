#include "hilsim/solvers/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilsim::solvers {

// Everything SUNDIALS, and what its callbacks need.
struct CvodeIntegrator::Sundials {
  CvodeIntegrator* owner = nullptr;  // its system, statistics and counting rhs()
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  std::span<const double> u;         // the inputs held over this advance
  std::vector<double> u_last, g;     // inputs of the last advance; indicator scratch
  std::vector<int> roots;
  bool initialised = false;
  double t_last = 0.0;               // where the last advance ended
  long seen_jac = 0, seen_etf = 0, seen_ncf = 0;  // CVODE counters since the last (re)init
  std::array<char, 256> error{};     // CVODE's last error message

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) {
    auto* s = static_cast<Sundials*>(self);
    const std::size_t n = s->owner->system_.num_states();
    s->owner->rhs(t, {N_VGetArrayPointer(y), n}, s->u, {N_VGetArrayPointer(ydot), n});  // counted there
    return 0;
  }
  static int roots_fn(sunrealtype t, N_Vector y, sunrealtype* g, void* self) {
    auto* s = static_cast<Sundials*>(self);
    const models::Subsystem& system = s->owner->system_;
    system.event_indicators(t, {N_VGetArrayPointer(y), system.num_states()}, s->u,
                            {g, system.num_event_indicators()});
    return 0;
  }
  static void on_error(int, const char*, const char*, char* msg, void* self) {
    auto& e = static_cast<Sundials*>(self)->error;
    std::strncpy(e.data(), msg, e.size() - 1);
  }

  // Adds what CVODE counted since the last (re)init to the statistics.
  void harvest() {
    long jac = 0, etf = 0, ncf = 0;
    CVodeGetNumJacEvals(mem, &jac);
    CVodeGetNumErrTestFails(mem, &etf);
    CVodeGetNumNonlinSolvConvFails(mem, &ncf);
    SolverStats& stats = owner->stats_;
    stats.jacobian_evaluations += static_cast<std::uint64_t>(jac - seen_jac);
    stats.error_test_failures += static_cast<std::uint64_t>(etf - seen_etf);
    stats.convergence_failures += static_cast<std::uint64_t>(ncf - seen_ncf);
    seen_jac = jac, seen_etf = etf, seen_ncf = ncf;
  }
  // Restarts at t from y. (Seeding the first step with the last one taken
  // was tried: on the engine it raised error-test failures by 80 %.)
  int reinit(double t) {
    harvest();
    seen_jac = seen_etf = seen_ncf = 0;
    return CVodeReInit(mem, t, y);
  }

  ~Sundials() {
    if (mem) CVodeFree(&mem);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {

void check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE set-up: ") + call + " failed with flag " + std::to_string(flag));
}

// Static text for a CVODE return flag (CVodeGetReturnFlagName allocates).
const char* flag_text(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK: return "CV_TOO_MUCH_WORK: more internal steps than solver.max_steps";
    case CV_TOO_MUCH_ACC: return "CV_TOO_MUCH_ACC: the tolerances cannot be met";
    case CV_ERR_FAILURE: return "CV_ERR_FAILURE: repeated error-test failures";
    case CV_CONV_FAILURE: return "CV_CONV_FAILURE: repeated nonlinear convergence failures";
    case CV_LSETUP_FAIL: return "CV_LSETUP_FAIL: the linear solver set-up failed";
    case CV_LSOLVE_FAIL: return "CV_LSOLVE_FAIL: the linear solve failed";
    case CV_RHSFUNC_FAIL: return "CV_RHSFUNC_FAIL: the right-hand side failed";
    case CV_RTFUNC_FAIL: return "CV_RTFUNC_FAIL: the event indicators failed";
    case CV_TOO_CLOSE: return "CV_TOO_CLOSE: the interval is too short";
    default: return "CVODE error";
  }
}

}  // namespace

CvodeIntegrator::CvodeIntegrator(const models::Subsystem& system, SolverSettings settings, Method method)
    : Integrator(system, std::move(settings)), s_(std::make_unique<Sundials>()) {
  Sundials& s = *s_;
  const auto n = static_cast<sunindextype>(system.num_states());
  if (n == 0) throw std::invalid_argument("CVODE needs a partition with states");
  s.owner = this;
  s.u_last.assign(system.num_inputs(), 0.0);
  s.g.assign(system.num_event_indicators(), 0.0);
  s.roots.assign(system.num_event_indicators(), 0);
  check(SUNContext_Create(nullptr, &s.ctx), "SUNContext_Create");
  s.y = N_VNewEmpty_Serial(n, s.ctx);
  s.abstol = N_VNew_Serial(n, s.ctx);
  s.mem = CVodeCreate(method == Method::bdf ? CV_BDF : CV_ADAMS, s.ctx);
  if (!s.y || !s.abstol || !s.mem) throw std::runtime_error("CVODE set-up: out of memory");
  // Absolute tolerance per state: atol times the state's nominal magnitude.
  for (sunindextype i = 0; i < n; ++i)
    NV_Ith_S(s.abstol, i) = settings_.atol * system.states()[static_cast<std::size_t>(i)].nominal;
  // CVodeInit needs an initial vector; the real one arrives with the first
  // advance, which re-initialises.
  std::vector<double> x0(system.num_states());
  system.initial_state(x0);
  N_VSetArrayPointer(x0.data(), s.y);
  check(CVodeInit(s.mem, Sundials::rhs, 0.0, s.y), "CVodeInit");
  N_VSetArrayPointer(nullptr, s.y);
  check(CVodeSetUserData(s.mem, &s), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(s.mem, Sundials::on_error, &s), "CVodeSetErrHandlerFn");
  check(CVodeSVtolerances(s.mem, settings_.rtol, s.abstol), "CVodeSVtolerances");
  check(CVodeSetMaxStep(s.mem, settings_.step_s), "CVodeSetMaxStep");
  if (settings_.max_order > 0) check(CVodeSetMaxOrd(s.mem, settings_.max_order), "CVodeSetMaxOrd");
  if (method == Method::bdf) {
    s.A = SUNDenseMatrix(n, n, s.ctx);
    s.LS = SUNLinSol_Dense(s.abstol, s.A, s.ctx);
    check(CVodeSetLinearSolver(s.mem, s.LS, s.A), "CVodeSetLinearSolver");
  } else {
    s.NLS = SUNNonlinSol_FixedPoint(s.abstol, 0, s.ctx);
    check(CVodeSetNonlinearSolver(s.mem, s.NLS), "CVodeSetNonlinearSolver");
  }
  if (!s.g.empty()) check(CVodeRootInit(s.mem, static_cast<int>(s.g.size()), Sundials::roots_fn), "CVodeRootInit");
}

CvodeIntegrator::~CvodeIntegrator() = default;

StepResult CvodeIntegrator::do_advance(double t_s, double t_end_s, std::span<const double> u,
                                       std::span<double> x) {
  Sundials& s = *s_;
  N_VSetArrayPointer(x.data(), s.y);
  s.u = u;
  bool restart = !s.initialised || reinit_pending_ || t_s != s.t_last || !std::equal(u.begin(), u.end(), s.u_last.begin());
  if (!s.g.empty()) {
    system_.event_indicators(t_s, x, u, s.g);
    if (apply_crossings(t_s, u, x, s.g)) restart = true;
  }
  if (restart) {
    if (int flag = s.reinit(t_s); flag < 0) return {false, flag, "CVodeReInit failed"};
    s.initialised = true;
    reinit_pending_ = false;
  }
  std::copy(u.begin(), u.end(), s.u_last.begin());
  CVodeSetStopTime(s.mem, t_end_s);

  StepResult result;
  long steps = 0;
  double t = t_s;
  while (t < t_end_s) {
    if (steps == settings_.max_steps) {
      result = {false, CV_TOO_MUCH_WORK, flag_text(CV_TOO_MUCH_WORK)};
      break;
    }
    sunrealtype t_ret = t;
    const int flag = CVode(s.mem, t_end_s, s.y, &t_ret, CV_ONE_STEP);
    if (flag < 0) {
      result = {false, flag, s.error[0] ? s.error.data() : flag_text(flag)};
      break;
    }
    ++steps;
    sunrealtype h = 0.0;
    CVodeGetLastStep(s.mem, &h);
    record_step(h);
    t = t_ret;
    bool event = completed_step(t, u, x);
    if (flag == CV_ROOT_RETURN) {
      // CVODE returns just past the root; its root information decides
      // which indicators crossed even where g is still ~0.
      CVodeGetRootInfo(s.mem, s.roots.data());
      system_.event_indicators(t, x, u, s.g);
      for (std::size_t i = 0; i < s.g.size(); ++i)
        if (s.roots[i] != 0) s.g[i] = s.roots[i] > 0 ? std::max(s.g[i], 0.0) : std::min(s.g[i], -1e-300);
      apply_crossings(t, u, x, s.g);
      event = true;
    }
    if (event) {
      if (int f = s.reinit(t); f < 0) {
        result = {false, f, "CVodeReInit failed"};
        break;
      }
      reinit_pending_ = false;
    }
    if (flag == CV_TSTOP_RETURN) break;
  }
  s.harvest();
  s.t_last = t;
  N_VSetArrayPointer(nullptr, s.y);
  return result;
}

}  // namespace hilsim::solvers
