#include "hilsim/solvers/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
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
  std::span<double> x;               // the partition's whole state over this advance
  // What CVODE integrates: every state but the held ones (Port::held), in
  // y. Held states stay in x, where an event that only samples sets them
  // without touching CVODE's history.
  std::vector<std::size_t> integrated;
  std::vector<double> dx;            // the whole state's derivatives
  std::vector<double> u_last, g;     // the inputs where the last advance ended; indicator scratch
  std::vector<double> u_size;        // per input: the largest |u| so far
  std::vector<int> roots;
  // BDF: df/dx differenced by us (grouped columns), and the last one kept
  // so that a restart need not difference it again.
  std::optional<FiniteDifferenceJacobian> differences;
  std::vector<double> last_jacobian;  // n x n, column-major
  bool sparse = false;                // A is CSC on the pattern, solved by KLU
  long klu_pattern = -1;              // the pattern version KLU last analysed
  long jacobian_age = -1;       // steps since the last one was differenced; -1: none yet
  bool reuse_at_restart = false;  // the next call after a restart takes last_jacobian
  bool initialised = false;
  double t_last = 0.0;               // where the last advance ended
  long seen_etf = 0, seen_ncf = 0, seen_steps = 0;  // CVODE counters since the last (re)init
  std::array<char, 256> error{};     // CVODE's last error message

  void to_x(const double* y_values) {
    for (std::size_t k = 0; k < integrated.size(); ++k) x[integrated[k]] = y_values[k];
  }
  void from_x(double* y_values) const {
    for (std::size_t k = 0; k < integrated.size(); ++k) y_values[k] = x[integrated[k]];
  }
  // Whether the inputs jump at the start of this advance: under a
  // zero-order hold by the change of the held value, under a first-order
  // hold by the gap between the last line's end and this one's start.
  // An input's size is the largest magnitude it has had at a boundary in
  // this run (a continued run starts afresh): a pulsating flow that starts
  // from zero at each valve opening is measured against its peak, not
  // against the zero.
  bool inputs_moved(std::span<const double> u_now) {
    const double r = owner->settings_.input_restart_threshold;
    bool moved = false;
    for (std::size_t i = 0; i < u_now.size(); ++i) {
      u_size[i] = std::max(u_size[i], std::abs(u_now[i]));
      moved |= std::abs(u_now[i] - u_last[i]) > r * u_size[i];
    }
    return moved;
  }
  bool y_is_x() const {
    const double* y_values = N_VGetArrayPointer(y);
    for (std::size_t k = 0; k < integrated.size(); ++k)
      if (y_values[k] != x[integrated[k]]) return false;
    return true;
  }
  // f at (t, y): the whole state's derivatives, those CVODE integrates kept.
  void f(double t, const double* y_values, double* f_values) {
    to_x(y_values);
    owner->rhs(t, x, dx);  // counted there
    for (std::size_t k = 0; k < integrated.size(); ++k) f_values[k] = dx[integrated[k]];
  }

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) {
    static_cast<Sundials*>(self)->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  }
  static int roots_fn(sunrealtype t, N_Vector y, sunrealtype* g, void* self) {
    auto* s = static_cast<Sundials*>(self);
    const models::Subsystem& system = s->owner->system_;
    s->to_x(N_VGetArrayPointer(y));
    system.event_indicators(t, s->x, s->owner->inputs_at(t), {g, system.num_event_indicators()});
    return 0;
  }
  // CVODE asks at its first step after a restart, every 51 steps (its
  // msbj) and after a Newton failure; only the first of these reuses.
  static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* self, N_Vector, N_Vector, N_Vector) {
    auto* s = static_cast<Sundials*>(self);
    const std::size_t n = s->integrated.size();
    SolverStats& stats = s->owner->stats_;
    if (s->reuse_at_restart) {
      s->reuse_at_restart = false;
      ++stats.jacobians_reused;
    } else {
      s->differences->evaluate({N_VGetArrayPointer(y), n}, {N_VGetArrayPointer(fy), n}, s->last_jacobian.data(),
                               [&](std::span<const double> y_plus, std::span<double> f_plus) {
                                 s->f(t, y_plus.data(), f_plus.data());
                               });
      s->jacobian_age = 0;
      ++stats.jacobian_evaluations;
      stats.jacobian_pattern_growths = static_cast<std::uint64_t>(s->differences->pattern_growths());
    }
    if (s->sparse) return s->to_sparse(J);
    std::copy(s->last_jacobian.begin(), s->last_jacobian.end(), SUNDenseMatrix_Data(J));
    return 0;
  }
  // last_jacobian into J as CSC on the current pattern. J holds no more
  // than the pattern (CVODE zeroes all J holds at every set-up); a pattern
  // grown while learning makes it grow, and KLU analyse it afresh at its
  // next set-up: their only allocations.
  int to_sparse(SUNMatrix J) {
    const std::size_t n = integrated.size();
    const auto begin = differences->column_begin();
    const auto rows = differences->rows();
    const auto nnz = static_cast<sunindextype>(rows.size());
    if (SUNSparseMatrix_NNZ(J) < nnz && SUNSparseMatrix_Reallocate(J, nnz) != 0) return -1;
    sunindextype* ptrs = SUNSparseMatrix_IndexPointers(J);
    sunindextype* idx = SUNSparseMatrix_IndexValues(J);
    double* data = SUNSparseMatrix_Data(J);
    for (std::size_t j = 0; j <= n; ++j) ptrs[j] = static_cast<sunindextype>(begin[j]);
    for (std::size_t j = 0; j < n; ++j)
      for (std::uint32_t k = begin[j]; k < begin[j + 1]; ++k) {
        idx[k] = static_cast<sunindextype>(rows[k]);
        data[k] = last_jacobian[j * n + rows[k]];
      }
    if (differences->pattern_version() != klu_pattern) {
      klu_pattern = differences->pattern_version();
      if (SUNLinSol_KLUReInit(LS, J, nnz, SUNKLU_REINIT_PARTIAL) != SUNLS_SUCCESS) return -1;
    }
    return 0;
  }
  static void on_error(int, const char*, const char*, char* msg, void* self) {
    auto& e = static_cast<Sundials*>(self)->error;
    std::strncpy(e.data(), msg, e.size() - 1);
  }

  // Adds what CVODE counted since the last (re)init to the statistics.
  void harvest() {
    long etf = 0, ncf = 0;
    CVodeGetNumErrTestFails(mem, &etf);
    CVodeGetNumNonlinSolvConvFails(mem, &ncf);
    SolverStats& stats = owner->stats_;
    stats.error_test_failures += static_cast<std::uint64_t>(etf - seen_etf);
    stats.convergence_failures += static_cast<std::uint64_t>(ncf - seen_ncf);
    seen_etf = etf, seen_ncf = ncf;
  }
  // Restarts at t from y. (Seeding the first step with the last one taken
  // was tried: on the engine it raised error-test failures by 80 %.)
  int reinit(double t) {
    harvest();
    seen_etf = seen_ncf = seen_steps = 0;
    if (initialised) ++owner->stats_.restarts;
    from_x(N_VGetArrayPointer(y));
    reuse_at_restart = jacobian_age >= 0 && jacobian_age <= owner->settings_.jacobian_max_age;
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
  std::vector<models::Port> integrated;  // their ports: tolerances and differencing increments
  for (std::size_t i = 0; i < system.num_states(); ++i)
    if (!system.states()[i].held) {
      s.integrated.push_back(i);
      integrated.push_back(system.states()[i]);
    }
  const auto n = static_cast<sunindextype>(s.integrated.size());
  if (n == 0) throw std::invalid_argument("CVODE needs a partition with states that are not all held");
  s.owner = this;
  s.dx.assign(system.num_states(), 0.0);
  s.u_last.assign(system.num_inputs(), 0.0);
  s.u_size.assign(system.num_inputs(), 0.0);
  s.g.assign(system.num_event_indicators(), 0.0);
  s.roots.assign(system.num_event_indicators(), 0);
  check(SUNContext_Create(nullptr, &s.ctx), "SUNContext_Create");
  s.y = N_VNew_Serial(n, s.ctx);
  s.abstol = N_VNew_Serial(n, s.ctx);
  s.mem = CVodeCreate(method == Method::bdf ? CV_BDF : CV_ADAMS, s.ctx);
  if (!s.y || !s.abstol || !s.mem) throw std::runtime_error("CVODE set-up: out of memory");
  // Absolute tolerance per state: atol times the state's nominal magnitude.
  for (sunindextype k = 0; k < n; ++k) NV_Ith_S(s.abstol, k) = settings_.atol * integrated[static_cast<std::size_t>(k)].nominal;
  // CVodeInit needs an initial vector; the real one arrives with the first
  // advance, which re-initialises.
  std::vector<double> x0(system.num_states());
  system.initial_state(x0);
  s.x = x0;
  s.from_x(N_VGetArrayPointer(s.y));
  s.x = {};
  check(CVodeInit(s.mem, Sundials::rhs, 0.0, s.y), "CVodeInit");
  check(CVodeSetUserData(s.mem, &s), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(s.mem, Sundials::on_error, &s), "CVodeSetErrHandlerFn");
  check(CVodeSVtolerances(s.mem, settings_.rtol, s.abstol), "CVodeSVtolerances");
  check(CVodeSetMaxStep(s.mem, settings_.step_s), "CVodeSetMaxStep");
  if (settings_.max_order > 0) check(CVodeSetMaxOrd(s.mem, settings_.max_order), "CVodeSetMaxOrd");
  if (method == Method::bdf) {
    s.sparse = settings_.linear_solver == "klu";
    s.A = s.sparse ? SUNSparseMatrix(n, n, n, CSC_MAT, s.ctx) : SUNDenseMatrix(n, n, s.ctx);  // the diagonal, to start
    s.LS = s.sparse ? SUNLinSol_KLU(s.abstol, s.A, s.ctx) : SUNLinSol_Dense(s.abstol, s.A, s.ctx);
    if (!s.A || !s.LS) throw std::runtime_error("CVODE set-up: out of memory");
    // CVODE initialises its linear solver at the first step after every
    // restart, and KLU's initialise throws its analysis away: KLU would
    // analyse (and allocate) at every restart. The pattern does not change
    // there; to_sparse() has it analysed afresh when it does.
    if (s.sparse) s.LS->ops->initialize = [](SUNLinearSolver) { return int{SUNLS_SUCCESS}; };
    check(CVodeSetLinearSolver(s.mem, s.LS, s.A), "CVodeSetLinearSolver");
    s.differences.emplace(integrated, settings_.jacobian);
    s.last_jacobian.assign(s.integrated.size() * s.integrated.size(), 0.0);
    check(CVodeSetJacFn(s.mem, Sundials::jacobian), "CVodeSetJacFn");
  } else {
    s.NLS = SUNNonlinSol_FixedPoint(s.abstol, 0, s.ctx);
    check(CVodeSetNonlinearSolver(s.mem, s.NLS), "CVodeSetNonlinearSolver");
  }
  if (!s.g.empty()) check(CVodeRootInit(s.mem, static_cast<int>(s.g.size()), Sundials::roots_fn), "CVodeRootInit");
}

CvodeIntegrator::~CvodeIntegrator() = default;

StepResult CvodeIntegrator::do_advance(double t_s, double t_end_s, std::span<double> x) {
  Sundials& s = *s_;
  s.x = x;
  // A restart where the inputs jump or x is not what CVODE left (an event
  // applied between advances, a restored state).
  const auto u_start = inputs_at(t_s);
  const bool inputs_jump = s.inputs_moved(u_start);  // first: it also keeps each input's size
  bool restart = inputs_jump || !s.initialised || reinit_pending_ || t_s != s.t_last || !s.y_is_x();
  if (!s.g.empty()) {
    system_.event_indicators(t_s, x, u_start, s.g);
    if (apply_crossings(t_s, x, s.g)) restart = true;
  }
  if (restart) {
    if (int flag = s.reinit(t_s); flag < 0) return {false, flag, "CVodeReInit failed"};
    s.initialised = true;
    reinit_pending_ = false;
  }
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
      // x held CVODE's trial points; its last accepted state is in y.
      s.to_x(N_VGetArrayPointer(s.y));
      result = {false, flag, s.error[0] ? s.error.data() : flag_text(flag)};
      break;
    }
    // After a root, CVODE hands back the rest of the step it had taken.
    long taken = 0;
    CVodeGetNumSteps(s.mem, &taken);
    if (taken > s.seen_steps) {
      s.seen_steps = taken;
      ++steps;
      if (s.jacobian_age >= 0) ++s.jacobian_age;
      sunrealtype h = 0.0;
      CVodeGetLastStep(s.mem, &h);
      record_step(h);
    }
    t = t_ret;
    s.to_x(N_VGetArrayPointer(s.y));
    bool event = completed_step(t, x);
    if (flag == CV_ROOT_RETURN) {
      // CVODE returns just past the root; its root information decides
      // which indicators crossed even where g is still ~0.
      CVodeGetRootInfo(s.mem, s.roots.data());
      system_.event_indicators(t, x, inputs_at(t), s.g);
      bool jump = false;
      for (std::size_t i = 0; i < s.g.size(); ++i) {
        if (s.roots[i] == 0) continue;
        s.g[i] = s.roots[i] > 0 ? std::max(s.g[i], 0.0) : std::min(s.g[i], -1e-300);
        jump |= settings_.restart_every_event ||
                system_.event_kind(i, s.roots[i] > 0 ? models::Crossing::rising : models::Crossing::falling) ==
                    models::EventKind::restart;
      }
      const bool updated = apply_crossings(t, x, s.g);
      // A sample or smooth crossing keeps CVODE's history, unless its
      // update moved a state CVODE integrates after all.
      if (jump || !s.y_is_x()) {
        event = true;
      } else if (!event) {
        reinit_pending_ = false;
        if (updated) ++stats_.events_without_restart;
      }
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
  const auto u_end = inputs_at(t);
  std::copy(u_end.begin(), u_end.end(), s.u_last.begin());
  return result;
}

}  // namespace hilsim::solvers
