// Model parameters: each declared once by the component that reads it, like
// its ports (name, unit, range, default, source), and their values as read
// from configs/: a flat set of named numbers, each remembering where it was
// written so that a bad or missing value can be reported as file:line.
// Models read them at construction, never later.
//
// A parameter struct lists its parameters once, as an X-macro of rows
// `X(field, key, unit, min, max, source[, default])`:
//
//   #define HILSIM_FRICTION_PARAMETERS(X) X(A_Pa, "friction.A_Pa", "Pa", 0, 5e5, "engine-model.md Crankshaft...")
//   struct FrictionParameters {
//     double A_Pa;
//     HILSIM_PARAMETERS(HILSIM_FRICTION_PARAMETERS);  // kParameters, read_declared()
//
// From that one list come the table (the parameter reference, an exported
// FMU's variables and their limits) and the reading (unit, range and type
// checks), so neither can drift from the other.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "hilsim/models/error.hpp"

namespace hilsim::models {

// Thrown at construction for a missing, unknown or out-of-range parameter.
// The message names the parameter file, line and key.
class ParameterError : public ErrorOf<ErrorKind::input> {
 public:
  using ErrorOf::ErrorOf;
};

// What a field holds: any number, a whole number (a count), or 0/1 (a switch).
enum class ParameterKind { real, whole, flag };

// A parameter as declared: a literal, so a struct's table can be constexpr.
struct ParameterSpec {
  std::string_view key;     // below the reader's prefix: "fuel.lhv_J_kg", or "count" of "valves.intake."
  std::string_view unit;    // the parameter file must write the same
  double min = 0.0, max = 0.0;  // where the model's equations hold
  std::string_view source;  // where those equations are written
  std::optional<double> default_value = {};  // the value a file may leave out; none: it must give it
  ParameterKind kind = ParameterKind::real;
};

template <class T>
constexpr ParameterSpec declared_as(ParameterSpec spec) {
  if constexpr (std::is_same_v<T, bool>) spec.kind = ParameterKind::flag;
  else if constexpr (std::is_integral_v<T>) spec.kind = ParameterKind::whole;
  return spec;
}

#define HILSIM_PARAMETER_SPEC(field, ...) \
  ::hilsim::models::declared_as<decltype(field)>(::hilsim::models::ParameterSpec{__VA_ARGS__}),
#define HILSIM_PARAMETER_READ(field, ...) \
  field = static_cast<decltype(field)>(p.get(kParameters[i++], prefix));

// In a parameter struct, after its fields: `static constexpr ParameterSpec
// kParameters[]`, the rows of LIST in order, and `read_declared(p, prefix)`,
// which sets each field from `p` (keys below `prefix`, "" for none).
#define HILSIM_PARAMETERS(LIST)                                                                         \
  static constexpr ::hilsim::models::ParameterSpec kParameters[] = {LIST(HILSIM_PARAMETER_SPEC)};      \
  void read_declared(const ::hilsim::models::ParameterSet& p, std::string_view prefix = {}) {          \
    std::size_t i = 0;                                                                                  \
    LIST(HILSIM_PARAMETER_READ)                                                                         \
  }                                                                                                     \
  static_assert(true)

class ParameterSet {
 public:
  struct Entry {
    double value = 0.0;
    std::string where;  // "file:line" of the value
    mutable bool used = false;
    std::string unit = {}, source = {};  // as the file gives them (an exported FMU shows them)
  };

  // `source` names the whole set (the parameter file) for messages about
  // keys that are missing from it.
  explicit ParameterSet(std::string source = "<built-in>");

  // `unit` as the file writes it: get() checks it against the declaration.
  void set(std::string key, double value, std::string where, std::string unit, std::string source = {});

  // The value of the parameter `spec` declares under `prefix`, its default
  // when the set has none (then added to the set, so that once a model is
  // built the set holds every value it read: an exported FMU lists them all).
  // Throws ParameterError naming the key and where it
  // is written for a missing one, a unit other than the declared one, a value
  // outside [min, max], or one not whole (not 0 or 1) where it must be.
  double get(const ParameterSpec& spec, std::string_view prefix = {}) const;

  // Throws ParameterError for the first key nobody asked for: a misspelt
  // parameter must not be silently ignored.
  void check_all_used() const;

  // Where `key` is written ("file:line"), or the set's source for a key it
  // lacks: for errors about a relation between parameters.
  std::string where(std::string_view key) const;

  const std::string& source() const { return source_; }
  // Every parameter, by key in order.
  const std::map<std::string, Entry, std::less<>>& entries() const { return entries_; }

 private:
  std::string source_;
  mutable std::map<std::string, Entry, std::less<>> entries_;  // get() adds the defaults it serves
};

// A model's parameters as its components declare them, each key once, with
// the components that read it (the parameter reference, an exported FMU's
// variables). A key that two components declare differently is a
// std::logic_error: the model would hold two ranges for one value.
class ParameterDeclarations {
 public:
  struct Declared {
    std::string key;  // the prefix and the spec's key
    ParameterSpec spec;
    std::vector<std::string> used_by;
  };
  void add(std::string_view component, std::span<const ParameterSpec> specs, std::string_view prefix = {});
  const std::vector<Declared>& all() const { return all_; }
  const Declared* find(std::string_view key) const;

 private:
  std::vector<Declared> all_;
};

}  // namespace hilsim::models
