// Model parameters as read from configs/: a flat set of named numbers, each
// remembering where it was written so that a bad or missing value can be
// reported as file:line. Models read them at construction, never later.
#pragma once

#include <map>
#include <string>
#include <string_view>

#include "hilsim/models/error.hpp"

namespace hilsim::models {

// Thrown at construction for a missing, unknown or out-of-range parameter.
// The message names the parameter file, line and key.
class ParameterError : public ErrorOf<ErrorKind::input> {
 public:
  using ErrorOf::ErrorOf;
};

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

  void set(std::string key, double value, std::string where, std::string unit = {}, std::string source = {});

  // The value of `key` (a dotted path such as "lag1.tau_s"), checked to lie
  // in [min, max]. Throws ParameterError naming the key and the range.
  double get(std::string_view key, double min, double max) const;

  // Throws ParameterError for the first key nobody asked for: a misspelt
  // parameter must not be silently ignored.
  void check_all_used() const;

  const std::string& source() const { return source_; }
  // Every parameter, by key in order.
  const std::map<std::string, Entry, std::less<>>& entries() const { return entries_; }

 private:
  std::string source_;
  std::map<std::string, Entry, std::less<>> entries_;
};

}  // namespace hilsim::models
