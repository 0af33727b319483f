// FMI 3.0 model exchange behind Instance (instance.hpp).
#include <cstdio>

#include "instance.hpp"
#include "library.hpp"

namespace hilsim::fmu {

namespace {

void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
  record(*static_cast<InstanceLog*>(env), status, category ? category : "", message ? message : "");
}

class Fmi3Instance final : public Instance {
 public:
  Fmi3Instance(const Fmu& fmu, const std::string& name, InstanceLog& log, std::size_t scratch)
      : f_(fmu.library().fmi3), path_(fmu.path()), reals_(scratch), ints_(scratch), bools_(new fmi3Boolean[scratch]()) {
    // FMI 3 takes the resources folder as a path ending in a separator.
    const std::string resources = fmu.folder() + "/resources/";
    c_ = f_.instantiate(name.c_str(), fmu.description().token.c_str(), resources.c_str(), fmi3False, fmi3True, &log,
                        log_message);
    if (!c_) throw FmuError(fmu.path() + ": fmi3InstantiateModelExchange returned no instance for '" + name + "'");
  }
  ~Fmi3Instance() override {
    if (initialized_) f_.terminate(c_);
    f_.free_instance(c_);
  }

  EventResult initialize() override {
    check(f_.enter_initialization_mode(c_, fmi3False, 0.0, 0.0, fmi3False, 0.0), "fmi3EnterInitializationMode");
    check(f_.exit_initialization_mode(c_), "fmi3ExitInitializationMode");
    initialized_ = true;
    EventResult r;
    check(iterate(r), "fmi3UpdateDiscreteStates");
    if (!r.terminate) check(f_.enter_continuous_time_mode(c_), "fmi3EnterContinuousTimeMode");
    return r;
  }

  Status set_time(double t) override { return call("fmi3SetTime", f_.set_time(c_, t)); }
  Status set_states(std::span<const double> x) override {
    return call("fmi3SetContinuousStates", f_.set_continuous_states(c_, x.data(), x.size()));
  }
  Status get_states(std::span<double> x) override {
    return call("fmi3GetContinuousStates", f_.get_continuous_states(c_, x.data(), x.size()));
  }
  Status get_nominals(std::span<double> n) override {
    return call("fmi3GetNominalsOfContinuousStates", f_.get_nominals(c_, n.data(), n.size()));
  }
  Status get_derivatives(std::span<double> dx) override {
    return call("fmi3GetContinuousStateDerivatives", f_.get_derivatives(c_, dx.data(), dx.size()));
  }
  Status get_indicators(std::span<double> g) override {
    return call("fmi3GetEventIndicators", f_.get_event_indicators(c_, g.data(), g.size()));
  }
  Status set_values(const Refs& r, std::span<const double> v) override {
    return set_grouped(
        r, v, reals_.data(), ints_.data(), bools_.get(),
        [&] { return call("fmi3SetFloat64", f_.set_float64(c_, r.real.data(), r.real.size(), reals_.data(), r.real.size())); },
        [&] { return call("fmi3SetInt32", f_.set_int32(c_, r.integer.data(), r.integer.size(), ints_.data(), r.integer.size())); },
        [&] { return call("fmi3SetBoolean", f_.set_boolean(c_, r.boolean.data(), r.boolean.size(), bools_.get(), r.boolean.size())); });
  }
  Status get_values(const Refs& r, std::span<double> v) override {
    return get_grouped(
        r, v, reals_.data(), ints_.data(), bools_.get(),
        [&] { return call("fmi3GetFloat64", f_.get_float64(c_, r.real.data(), r.real.size(), reals_.data(), r.real.size())); },
        [&] { return call("fmi3GetInt32", f_.get_int32(c_, r.integer.data(), r.integer.size(), ints_.data(), r.integer.size())); },
        [&] { return call("fmi3GetBoolean", f_.get_boolean(c_, r.boolean.data(), r.boolean.size(), bools_.get(), r.boolean.size())); });
  }
  Status event(EventResult& r, const Refs* discrete, std::span<const double> values) override {
    Status s = call("fmi3EnterEventMode", f_.enter_event_mode(c_));
    if (s >= error) return s;
    if (discrete) s = std::max(s, set_values(*discrete, values));
    if (s >= error) return s;
    r = {};
    s = std::max(s, iterate(r));
    if (s >= error || r.terminate) return s;
    return std::max(s, call("fmi3EnterContinuousTimeMode", f_.enter_continuous_time_mode(c_)));
  }
  Status completed_step(bool& enter_event_mode, bool& terminate) override {
    fmi3Boolean event = fmi3False, end = fmi3False;
    const Status s = call("fmi3CompletedIntegratorStep", f_.completed_integrator_step(c_, fmi3True, &event, &end));
    enter_event_mode = event, terminate = end;
    return s;
  }

 private:
  Status iterate(EventResult& r) {
    fmi3Boolean again = fmi3True, end = fmi3False, nominals = fmi3False, values = fmi3False, defined = fmi3False;
    fmi3Float64 next = 0.0;
    Status worst = ok;
    while (again && !end) {
      worst = std::max(worst, call("fmi3UpdateDiscreteStates",
                                   f_.update_discrete_states(c_, &again, &end, &nominals, &values, &defined, &next)));
      if (worst >= error) return worst;
      r.states_changed = r.states_changed || values;
    }
    r.terminate = end;
    r.next_time_s = defined ? next : models::kNoEvent;
    return worst;
  }
  Status call(const char* name, fmi3Status s) {
    last_call = name;
    return static_cast<Status>(s);
  }
  void check(int s, const std::string& what) {
    if (s >= error) throw FmuError(path_ + ": " + what + " returned " + status_name(3, s));
  }

  const Fmi3Functions& f_;
  std::string path_;
  fmi3Instance c_ = nullptr;
  bool initialized_ = false;
  std::vector<fmi3Float64> reals_;
  std::vector<fmi3Int32> ints_;
  std::unique_ptr<fmi3Boolean[]> bools_;  // fmi3Boolean is bool: no std::vector<bool>
};

}  // namespace

std::unique_ptr<Instance> make_fmi3_instance(const Fmu& fmu, const std::string& name, InstanceLog& log,
                                             std::size_t scratch) {
  return std::make_unique<Fmi3Instance>(fmu, name, log, scratch);
}

}  // namespace hilsim::fmu
