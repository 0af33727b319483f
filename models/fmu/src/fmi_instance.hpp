// Instance (instance.hpp) written once over an FMI version's API: `Api`
// instantiates in its constructor and frees in its destructor, and wraps
// each function in a method returning a Call (the function's name beside
// its status), with one signature for both versions:
//
//   enter_initialization_mode(), exit_initialization_mode(), terminate(),
//   enter_event_mode(), enter_continuous_time_mode(),
//   update_discrete_states(again, end, states_changed, next_defined, next),
//   completed_step(enter_event_mode, terminate), set_time(t),
//   set_states(x), get_states(x), get_nominals(n), get_derivatives(dx),
//   get_indicators(g), set_real/set_int/set_bool(vr, n, values),
//   get_real/get_int/get_bool(vr, n, values)
//
// and the types Real, Int, Bool and the number `version`.
#pragma once

#include <algorithm>

#include "instance.hpp"

namespace hilsim::fmu {

struct Call {
  const char* function;
  int status;
};

template <class Api>
class FmiInstance final : public Instance {
 public:
  // `scratch`: the most integer or boolean values one call converts.
  FmiInstance(const Fmu& fmu, const std::string& name, models::MessageLog& log, std::size_t scratch)
      : api_(fmu, name, log),
        path_(fmu.path()),
        reals_(new typename Api::Real[scratch]()),
        ints_(new typename Api::Int[scratch]()),
        bools_(new typename Api::Bool[scratch]()) {}
  ~FmiInstance() override {
    if (initialized_) api_.terminate();
  }

  EventResult initialize() override {
    check(api_.enter_initialization_mode());
    check(api_.exit_initialization_mode());
    initialized_ = true;
    EventResult r;
    check_status(iterate(r));
    if (!r.terminate) check(api_.enter_continuous_time_mode());
    return r;
  }

  Status set_time(double t) override { return call(api_.set_time(t)); }
  Status set_states(std::span<const double> x) override { return call(api_.set_states(x)); }
  Status get_states(std::span<double> x) override { return call(api_.get_states(x)); }
  Status get_nominals(std::span<double> n) override { return call(api_.get_nominals(n)); }
  Status get_derivatives(std::span<double> dx) override { return call(api_.get_derivatives(dx)); }
  Status get_indicators(std::span<double> g) override { return call(api_.get_indicators(g)); }

  // A group's values from the port vector into one call per type.
  Status set_values(const Refs& r, std::span<const double> v) override {
    Status worst = ok;
    if (!r.real.empty()) {
      for (std::size_t i = 0; i < r.real.size(); ++i) reals_[i] = v[r.real_at[i]];
      worst = std::max(worst, call(api_.set_real(r.real.data(), r.real.size(), reals_.get())));
    }
    if (!r.integer.empty()) {
      for (std::size_t i = 0; i < r.integer.size(); ++i) ints_[i] = static_cast<typename Api::Int>(v[r.integer_at[i]]);
      worst = std::max(worst, call(api_.set_int(r.integer.data(), r.integer.size(), ints_.get())));
    }
    if (!r.boolean.empty()) {
      for (std::size_t i = 0; i < r.boolean.size(); ++i) bools_[i] = v[r.boolean_at[i]] != 0.0;
      worst = std::max(worst, call(api_.set_bool(r.boolean.data(), r.boolean.size(), bools_.get())));
    }
    return worst;
  }
  Status get_values(const Refs& r, std::span<double> v) override {
    Status worst = ok;
    if (!r.real.empty()) {
      worst = std::max(worst, call(api_.get_real(r.real.data(), r.real.size(), reals_.get())));
      for (std::size_t i = 0; i < r.real.size(); ++i) v[r.real_at[i]] = reals_[i];
    }
    if (!r.integer.empty()) {
      worst = std::max(worst, call(api_.get_int(r.integer.data(), r.integer.size(), ints_.get())));
      for (std::size_t i = 0; i < r.integer.size(); ++i) v[r.integer_at[i]] = ints_[i];
    }
    if (!r.boolean.empty()) {
      worst = std::max(worst, call(api_.get_bool(r.boolean.data(), r.boolean.size(), bools_.get())));
      for (std::size_t i = 0; i < r.boolean.size(); ++i) v[r.boolean_at[i]] = bools_[i] ? 1.0 : 0.0;
    }
    return worst;
  }

  Status event(EventResult& r, const Refs* discrete, std::span<const double> values) override {
    Status s = call(api_.enter_event_mode());
    if (s >= error) return s;
    if (discrete) s = std::max(s, set_values(*discrete, values));
    if (s >= error) return s;
    r = {};
    s = std::max(s, iterate(r));
    if (s >= error || r.terminate) return s;
    return std::max(s, call(api_.enter_continuous_time_mode()));
  }
  Status completed_step(bool& enter_event_mode, bool& terminate) override {
    return call(api_.completed_step(enter_event_mode, terminate));
  }

 private:
  // The discrete-state iteration, until the FMU needs no further one.
  Status iterate(EventResult& r) {
    bool again = true, end = false;
    Status worst = ok;
    while (again && !end) {
      bool changed = false, defined = false;
      double next = 0.0;
      worst = std::max(worst, call(api_.update_discrete_states(again, end, changed, defined, next)));
      if (worst >= error) return worst;
      r.states_changed = r.states_changed || changed;
      r.next_time_s = defined ? next : models::kNoEvent;
    }
    r.terminate = end;
    return worst;
  }
  Status call(Call c) {
    last_call = c.function;
    return static_cast<Status>(c.status);
  }
  void check(Call c) { check_status(call(c)); }
  void check_status(Status s) const {
    if (s >= error) throw FmuError(path_ + ": " + last_call + " returned " + status_name(Api::version, s));
  }

  Api api_;
  std::string path_;
  bool initialized_ = false;
  std::unique_ptr<typename Api::Real[]> reals_;
  std::unique_ptr<typename Api::Int[]> ints_;
  std::unique_ptr<typename Api::Bool[]> bools_;  // fmi3Boolean is bool: no std::vector<bool>
};

}  // namespace hilsim::fmu
