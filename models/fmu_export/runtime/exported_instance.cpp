#include "exported_instance.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace hilsim::fmu_export {

namespace {

const char* mode_name(ExportedInstance::Mode m) {
  switch (m) {
    case ExportedInstance::Mode::instantiated: return "instantiated";
    case ExportedInstance::Mode::initialization: return "initialization mode";
    case ExportedInstance::Mode::event: return "event mode";
    case ExportedInstance::Mode::continuous: return "continuous-time mode";
    case ExportedInstance::Mode::terminated: return "terminated";
  }
  return "?";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ExportError(path + ": cannot read the FMU's part description (is the resources folder there?)");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

ExportedInstance::ExportedInstance(int fmi_version, const std::string& resources, const std::string& token,
                                   Logger logger)
    : logger_(std::move(logger)), fmi_version_(fmi_version) {
  const std::string file = resources + "/" + kPartResource;
  resource_ = read_part_resource(read_file(file), file);
  if (token != resource_.token)
    throw ExportError("instantiated with the token '" + token + "', but this FMU's is '" + resource_.token + "'");
  part_ = std::make_unique<ExportedPart>(resource_.spec);
  for (const Variable& v : part_->variables())
    if (v.kind == Kind::parameter) parameters_.push_back(v.start);
  start();
}

void ExportedInstance::set_debug_logging(bool on, const std::vector<std::string>& categories) {
  log_events_ = on && (categories.empty() || std::find(categories.begin(), categories.end(), "logEvents") != categories.end());
}

bool ExportedInstance::in(const char* fn, std::initializer_list<Mode> modes) {
  if (std::find(modes.begin(), modes.end(), mode_) != modes.end()) return true;
  fail(fn, std::string("not allowed in ") + mode_name(mode_));
  return false;
}

Status ExportedInstance::fail(const char* fn, const std::string& why) {
  logger_(error, "logStatusError", std::string(fn) + ": " + why);
  return error;
}

void ExportedInstance::rebuild() {
  if (!rebuild_needed_) return;
  PartSpec spec = resource_.spec;
  std::size_t k = 0;
  for (const Variable& v : part_->variables()) {
    if (v.kind != Kind::parameter) continue;
    const std::string key = v.name.substr(std::string(parameter_prefix).size());
    const models::ParameterSet::Entry& e = resource_.spec.parameters.entries().find(key)->second;
    if (parameters_[k] != e.value) spec.parameters.set(key, parameters_[k], "set by the importer", e.unit, e.source);
    ++k;
  }
  part_ = std::make_unique<ExportedPart>(spec);  // throws ParameterError for a value out of its range
  rebuild_needed_ = false;
  const std::vector<double> inputs = u_;  // as the importer set them
  start();
  u_ = inputs;
}

void ExportedInstance::start() {
  const models::Subsystem& s = part_->system();
  x_.assign(s.num_states(), 0.0);
  s.initial_state(x_);
  u_.assign(s.num_inputs(), 0.0);
  for (const Variable& v : part_->variables())
    if (v.kind == Kind::input) u_[v.index] = v.start;
  y_.assign(s.num_outputs(), 0.0);
  dx_.assign(s.num_states(), 0.0);
  g_.assign(s.num_event_indicators(), 0.0);
  x_before_.assign(s.num_states(), 0.0);
  side_.assign(g_.size(), 0);
  side_before_.assign(g_.size(), 0);
  crossed_.assign(g_.size(), models::Crossing::none);
  sides_known_ = false;
  t_completed_ = t_event_ = kNever;
  invalidate();
}

const std::vector<double>& ExportedInstance::outputs() {
  if (!y_ok_) part_->system().outputs(t_, x_, u_, y_), y_ok_ = true;
  return y_;
}
const std::vector<double>& ExportedInstance::derivatives() {
  if (!dx_ok_) part_->system().derivatives(t_, x_, u_, dx_), dx_ok_ = true;
  return dx_;
}
const std::vector<double>& ExportedInstance::indicators() {
  if (!g_ok_) part_->system().event_indicators(t_, x_, u_, g_), g_ok_ = true;
  return g_;
}

Status ExportedInstance::checked(const char* fn) {
  if (const char* why = part_->system().failure()) return fail(fn, why);
  return ok;
}

Status ExportedInstance::setup_experiment(const char* fn, double start_time_s) {
  if (!in(fn, {Mode::instantiated})) return error;
  start_time_s_ = start_time_s;
  return ok;
}

Status ExportedInstance::enter_initialization_mode(const char* fn) {
  if (!in(fn, {Mode::instantiated})) return error;
  try {
    rebuild();
  } catch (const std::exception& e) {
    return fail(fn, e.what());
  }
  t_ = start_time_s_;
  invalidate();
  mode_ = Mode::initialization;
  return ok;
}

Status ExportedInstance::exit_initialization_mode(const char* fn) {
  if (!in(fn, {Mode::initialization})) return error;
  mode_ = Mode::event;  // model exchange: the initial event iteration follows
  return ok;
}

Status ExportedInstance::enter_event_mode(const char* fn) {
  // FMI 2 lets an importer enter event mode again from event mode; FMI 3 does not.
  if (fmi_version_ == 2 ? !in(fn, {Mode::continuous, Mode::event}) : !in(fn, {Mode::continuous})) return error;
  mode_ = Mode::event;
  return ok;
}

Status ExportedInstance::update_discrete_states(const char* fn, bool& again, bool& terminate, bool& states_changed,
                                                bool& next_time_defined, double& next_time_s) {
  if (!in(fn, {Mode::event})) return error;
  again = terminate = states_changed = next_time_defined = false;
  next_time_s = 0.0;
  const std::vector<double>& g = indicators();  // before the update: what crossed
  bool any = false;
  // A second update at the same time (an importer iterating its other
  // units, or entering event mode again) finds nothing new.
  if (sides_known_ && t_ != t_event_) {
    // The step announced at this very time ended at the crossing: compare with the sides before it.
    const std::vector<signed char>& ref = t_ == t_completed_ ? side_before_ : side_;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const signed char now = side_of(g[i]);
      crossed_[i] = ref[i] != 0 && now != ref[i] ? (now > 0 ? models::Crossing::rising : models::Crossing::falling)
                                                 : models::Crossing::none;
      any = any || crossed_[i] != models::Crossing::none;
    }
  }
  for (std::size_t i = 0; i < g.size(); ++i) side_[i] = side_before_[i] = side_of(g[i]);
  sides_known_ = sides_known_ || !g.empty();
  t_event_ = t_;
  const models::Subsystem& s = part_->system();
  const bool scheduled = s.next_time_event_s() <= t_ || step_event_;  // a time or step event of the part itself
  if (scheduled && !any) std::fill(crossed_.begin(), crossed_.end(), models::Crossing::none);
  step_event_ = false;
  if (any || scheduled) {
    x_before_ = x_;
    s.discrete_update(t_, x_, u_, crossed_);
    states_changed = x_ != x_before_;
    invalidate();
    if (const char* why = s.failure()) return fail(fn, why);
    if (log_events_) {
      std::string which;
      for (std::size_t i = 0; i < crossed_.size(); ++i)
        if (crossed_[i] != models::Crossing::none)
          which += (which.empty() ? "" : ", ") + std::to_string(i) + (crossed_[i] == models::Crossing::rising ? " rising" : " falling");
      std::ostringstream msg;
      msg << "event at t = " << t_ << " s: indicators " << which << " crossed; states "
          << (states_changed ? "changed" : "unchanged");
      logger_(ok, "logEvents", msg.str());
    }
  }
  next_time_s = s.next_time_event_s();
  next_time_defined = next_time_s != models::kNoEvent;
  if (!next_time_defined) next_time_s = 0.0;
  terminate = s.terminate_requested();
  return ok;
}

Status ExportedInstance::enter_continuous_time_mode(const char* fn) {
  if (!in(fn, {Mode::event})) return error;
  mode_ = Mode::continuous;
  return ok;
}

Status ExportedInstance::completed_integrator_step(const char* fn, bool& enter_event_mode, bool& terminate) {
  if (!in(fn, {Mode::continuous})) return error;
  enter_event_mode = terminate = false;
  // Just after an event here (an importer that handles the event before
  // announcing the step), or a second announcement of this step: the sides
  // stay those taken then.
  if (t_ != t_event_ && t_ != t_completed_ && !g_.empty()) {
    const std::vector<double>& g = indicators();
    side_before_ = side_;
    bool changed = false;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const signed char now = side_of(g[i]);
      changed = changed || (sides_known_ && side_before_[i] != 0 && now != side_before_[i]);
      side_[i] = now;
    }
    sides_known_ = true;
    // A crossing at this step that the importer did not stop at: an event now, one step late.
    enter_event_mode = changed;
  }
  t_completed_ = t_;
  const models::Subsystem& s = part_->system();
  if (s.needs_step_completed() && s.step_completed(t_, x_, u_)) step_event_ = enter_event_mode = true;
  terminate = s.terminate_requested();
  if (const char* why = s.failure()) return fail(fn, why);
  return ok;
}

Status ExportedInstance::terminate(const char* fn) {
  if (!in(fn, {Mode::event, Mode::continuous})) return error;
  mode_ = Mode::terminated;
  return ok;
}

Status ExportedInstance::reset(const char* fn) {
  (void)fn;
  parameters_.clear();
  for (const Variable& v : part_->variables())
    if (v.kind == Kind::parameter) parameters_.push_back(v.start);
  rebuild_needed_ = true;
  try {
    rebuild();
  } catch (const std::exception& e) {
    return fail(fn, e.what());
  }
  start();  // inputs back to their starts too
  t_ = start_time_s_ = 0.0;
  mode_ = Mode::instantiated;
  return ok;
}

Status ExportedInstance::set_time(const char* fn, double t_s) {
  if (!in(fn, {Mode::event, Mode::continuous})) return error;
  if (t_s != t_) t_ = t_s, invalidate();
  return ok;
}

Status ExportedInstance::set_continuous_states(const char* fn, const double* x, std::size_t n) {
  if (!in(fn, {Mode::continuous})) return error;
  if (n != x_.size()) return fail(fn, "got " + std::to_string(n) + " states, the FMU has " + std::to_string(x_.size()));
  std::copy(x, x + n, x_.begin());
  invalidate();
  return ok;
}

Status ExportedInstance::get_continuous_states(const char* fn, double* x, std::size_t n) {
  if (!in(fn, {Mode::initialization, Mode::event, Mode::continuous, Mode::terminated})) return error;
  if (n != x_.size()) return fail(fn, "asked for " + std::to_string(n) + " states, the FMU has " + std::to_string(x_.size()));
  std::copy(x_.begin(), x_.end(), x);
  return ok;
}

// Allowed in every mode (FMI 2 and 3).
Status ExportedInstance::get_nominals(const char* fn, double* nominals, std::size_t n) {
  if (n != x_.size()) return fail(fn, "asked for " + std::to_string(n) + " nominals, the FMU has " + std::to_string(x_.size()));
  for (std::size_t i = 0; i < n; ++i) nominals[i] = part_->system().states()[i].nominal;
  return ok;
}

Status ExportedInstance::get_derivatives(const char* fn, double* dx, std::size_t n) {
  // FMI 3 also in initialization mode, FMI 2 not.
  if (fmi_version_ == 3 ? !in(fn, {Mode::initialization, Mode::event, Mode::continuous, Mode::terminated})
                        : !in(fn, {Mode::event, Mode::continuous, Mode::terminated}))
    return error;
  if (n != x_.size()) return fail(fn, "asked for " + std::to_string(n) + " derivatives, the FMU has " + std::to_string(x_.size()));
  const std::vector<double>& d = derivatives();
  std::copy(d.begin(), d.end(), dx);
  return checked(fn);
}

Status ExportedInstance::get_event_indicators(const char* fn, double* g, std::size_t n) {
  if (!in(fn, {Mode::initialization, Mode::event, Mode::continuous, Mode::terminated})) return error;
  if (n != g_.size())
    return fail(fn, "asked for " + std::to_string(n) + " event indicators, the FMU has " + std::to_string(g_.size()));
  const std::vector<double>& z = indicators();
  std::copy(z.begin(), z.end(), g);
  // The first evaluation in continuous time is where the importer starts watching them.
  if (!sides_known_ && mode_ == Mode::continuous) {
    for (std::size_t i = 0; i < n; ++i) side_[i] = side_before_[i] = side_of(z[i]);
    sides_known_ = true;
  }
  return checked(fn);
}

Status ExportedInstance::get_real(const char* fn, const std::uint32_t* vr, std::size_t n, double* values) {
  if (!in(fn, {Mode::initialization, Mode::event, Mode::continuous, Mode::terminated})) return error;
  const auto& vars = part_->variables();
  for (std::size_t i = 0; i < n; ++i) {
    if (vr[i] >= vars.size()) return fail(fn, "no variable with value reference " + std::to_string(vr[i]));
    const Variable& v = vars[vr[i]];
    switch (v.kind) {
      case Kind::time: values[i] = t_; break;
      case Kind::parameter: values[i] = parameters_[v.index]; break;
      case Kind::state: values[i] = x_[v.index]; break;
      case Kind::derivative: values[i] = derivatives()[v.index]; break;
      case Kind::input: values[i] = u_[v.index]; break;
      case Kind::output: values[i] = outputs()[v.index]; break;
      case Kind::indicator: values[i] = indicators()[v.index]; break;
    }
  }
  return checked(fn);
}

Status ExportedInstance::set_real(const char* fn, const std::uint32_t* vr, std::size_t n, const double* values) {
  // The whole call is checked before any of it is applied: an Error leaves the instance as it was.
  const auto& vars = part_->variables();
  bool parameters = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (vr[i] >= vars.size()) return fail(fn, "no variable with value reference " + std::to_string(vr[i]));
    const Variable& v = vars[vr[i]];
    if (v.kind == Kind::parameter) {
      // Fixed parameters: before initialisation ends.
      if (!in(fn, {Mode::instantiated, Mode::initialization})) return error;
      parameters = true;
    } else if (v.kind == Kind::input) {
      if (!in(fn, {Mode::instantiated, Mode::initialization, Mode::event, Mode::continuous})) return error;
    } else {
      return fail(fn, "'" + v.name + "' is not a parameter or an input: it cannot be set");
    }
  }
  const std::vector<double> before = parameters_;
  for (std::size_t i = 0; i < n; ++i) {
    const Variable& v = vars[vr[i]];
    if (v.kind == Kind::parameter && parameters_[v.index] != values[i])
      parameters_[v.index] = values[i], rebuild_needed_ = true;
    else if (v.kind == Kind::input && u_[v.index] != values[i])
      u_[v.index] = values[i], invalidate();
  }
  // Set in initialization mode, a parameter takes effect at once; one the
  // model refuses is taken back.
  if (parameters && rebuild_needed_ && mode_ == Mode::initialization) {
    try {
      rebuild();
    } catch (const std::exception& e) {
      parameters_ = before;
      rebuild_needed_ = false;
      return fail(fn, e.what());
    }
  }
  return ok;
}

Status ExportedInstance::no_variables(const char* fn, std::size_t n) {
  if (n == 0) return ok;
  return fail(fn, "this FMU has only Real (Float64) variables");
}

Status ExportedInstance::unsupported(const char* fn) { return fail(fn, "not provided by this FMU"); }

}  // namespace hilsim::fmu_export
