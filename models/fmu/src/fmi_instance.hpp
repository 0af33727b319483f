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
//   get_indicators(g), get(type, vr, n, values), set(type, vr, n, values)
//   (values: an array of the C type with_c_type gives for the number type
//   `type`), set_text(type, vr, text) (one String, or Binary's bytes)
//
// and the type Bool (FMI 2's is an int, FMI 3's a bool) and the number
// `version`.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <cstdio>

#include "instance.hpp"

namespace hilsim::fmu {

struct Call {
  const char* function;
  int status;
};

template <class Api>
class FmiInstance final : public Instance {
 public:
  // `scratch`: the most values of one type one call passes.
  FmiInstance(const Fmu& fmu, const std::string& name, models::MessageLog& log, std::size_t scratch)
      : api_(fmu, name, log), path_(fmu.path()), scratch_(new std::byte[scratch * kLargest]) {}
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

  Status set_start(const Variable& var, const Value& value) override {
    const std::uint32_t vr = var.value_reference;
    if (const auto* text = std::get_if<std::string>(&value)) return call(api_.set_text(var.type, &vr, *text));
    return with_c_type(var.type, [&](auto zero) {
      const auto x = number_as<decltype(zero)>(value);
      return call(api_.set(var.type, &vr, 1, &x));
    });
  }

  // A group's values from the port vector, one call per type.
  Status set_values(const Refs& r, std::span<const double> v) override {
    Status worst = ok;
    for (const Refs::OfType& t : r.types) {
      worst = std::max(worst, with_c_type(t.type, [&](auto zero) { return set_type<decltype(zero)>(t, v); }));
      if (worst >= error) break;
    }
    return worst;
  }
  Status get_values(const Refs& r, std::span<double> v) override {
    Status worst = ok;
    for (const Refs::OfType& t : r.types) {
      worst = std::max(worst, with_c_type(t.type, [&](auto zero) { return get_type<decltype(zero)>(t, v); }));
      if (worst >= error) break;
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
  static constexpr std::size_t kLargest = 8;  // bytes of the widest C type of a number (double, 64-bit integers)

  // f(T{}), T the C type that passes values of the number type `type`.
  template <class F>
  static Status with_c_type(Type type, F&& f) {
    switch (type) {
      case Type::float64: return f(double{});
      case Type::float32: return f(float{});
      case Type::int8: return f(std::int8_t{});
      case Type::uint8: return f(std::uint8_t{});
      case Type::int16: return f(std::int16_t{});
      case Type::uint16: return f(std::uint16_t{});
      case Type::int32: return f(std::int32_t{});
      case Type::uint32: return f(std::uint32_t{});
      case Type::int64: return f(std::int64_t{});
      case Type::uint64: return f(std::uint64_t{});
      case Type::boolean: return f(typename Api::Bool{});
      default: return fatal;  // no number: never in Refs, nor a start value's type
    }
  }
  // A start value read for T's type (read_value), so it fits T.
  template <class T>
  static T number_as(const Value& value) {
    if (const auto* i = std::get_if<std::int64_t>(&value)) return static_cast<T>(*i);
    if (const auto* u = std::get_if<std::uint64_t>(&value)) return static_cast<T>(*u);
    if (const auto* b = std::get_if<bool>(&value)) return static_cast<T>(*b);
    return static_cast<T>(std::get<double>(value));
  }

  template <class T>
  Status set_type(const Refs::OfType& t, std::span<const double> v) {
    T* out = reinterpret_cast<T*>(scratch_.get());
    for (std::size_t i = 0; i < t.vr.size(); ++i) {
      const double x = v[t.at[i]];
      if (!fits(t.type, x)) return refuse(*t.variables[i], x, "does not fit: expected ", port_range(t.type));
      out[i] = t.type == Type::boolean ? static_cast<T>(x != 0.0) : static_cast<T>(x);
    }
    return call(api_.set(t.type, t.vr.data(), t.vr.size(), out));
  }
  template <class T>
  Status get_type(const Refs::OfType& t, std::span<double> v) {
    T* in = reinterpret_cast<T*>(scratch_.get());
    const Status s = call(api_.get(t.type, t.vr.data(), t.vr.size(), in));
    if (s >= error) return s;
    for (std::size_t i = 0; i < t.vr.size(); ++i) {
      double& out = v[t.at[i]];
      if (t.type == Type::boolean)
        out = in[i] ? 1.0 : 0.0;
      else if (!to_port(in[i], out))  // +: a bool promoted, as to_chars takes none (never reached for one)
        return refuse(*t.variables[i], +in[i], "lies between two doubles, which hilsim's ports carry", "");
    }
    return s;
  }
  // Says why a value is refused, in `refusal` (no allocation): the variable, the value, `what` and `detail`.
  template <class V>
  Status refuse(const Variable& var, V value, const char* what, const char* detail) {
    char text[32];
    *std::to_chars(text, text + sizeof text - 1, value).ptr = '\0';
    std::snprintf(refusal, sizeof refusal, "%s '%s' = %s (%s) %s%s", to_string(var.causality), var.name.c_str(), text,
                  var.type_name.c_str(), what, detail);
    return error;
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
  // One type's values of a call, `scratch` of the widest: the C types are
  // made in it as they are written (a byte array's storage).
  std::unique_ptr<std::byte[]> scratch_;
};

}  // namespace hilsim::fmu
