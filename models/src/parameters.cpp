#include "hilsim/models/parameters.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace hilsim::models {

ParameterSet::ParameterSet(std::string source) : source_(std::move(source)) {}

void ParameterSet::set(std::string key, double value, std::string where, std::string unit, std::string source) {
  entries_[std::move(key)] = Entry{value, std::move(where), false, std::move(unit), std::move(source)};
}

double ParameterSet::get(const ParameterSpec& spec, std::string_view prefix) const {
  const std::string key = std::string(prefix) + std::string(spec.key);
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    if (spec.default_value) {
      entries_.emplace(key, Entry{*spec.default_value, source_ + " (the declared default)", true,
                                  std::string(spec.unit), std::string(spec.source)});
      return *spec.default_value;
    }
    // A misspelt key is the usual cause: name the closest one nobody used, and where it is.
    std::vector<std::string> unused;
    for (const auto& [k, e] : entries_)
      if (!e.used) unused.push_back(k);
    const std::optional<std::string> near = closest(key, unused);
    throw ParameterError(source_ + ": missing parameter '" + key + "' (" + std::string(spec.unit) + ")" +
                         (near ? " (" + entries_.find(*near)->second.where + " has '" + *near + "': misspelt?)" : ""));
  }
  const Entry& e = it->second;
  e.used = true;
  // The model does no unit conversion: a value in other units would be read as if in these.
  if (e.unit != spec.unit)
    throw ParameterError(e.where + ": parameter '" + key + "' is in '" + e.unit + "', expected '" +
                         std::string(spec.unit) + "' (hilsim converts no units)");
  std::ostringstream expected;
  switch (spec.kind) {
    case ParameterKind::real: expected << "a value in [" << spec.min << ", " << spec.max << "]"; break;
    case ParameterKind::whole: expected << "a whole number in [" << spec.min << ", " << spec.max << "]"; break;
    case ParameterKind::flag: expected << "0 or 1"; break;
  }
  const bool whole = spec.kind == ParameterKind::real || e.value == std::floor(e.value);
  if (!(e.value >= spec.min && e.value <= spec.max) || !whole) {
    std::ostringstream msg;
    msg << e.where << ": parameter '" << key << "' is " << e.value << ", expected " << expected.str();
    throw ParameterError(msg.str());
  }
  return e.value;
}

void ParameterSet::check_all_used() const {
  for (const auto& [key, e] : entries_) {
    if (!e.used) {
      throw ParameterError(e.where + ": parameter '" + key +
                           "' is not used by this model (misspelt?)");
    }
  }
}

std::string ParameterSet::where(std::string_view key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? source_ : it->second.where;
}

void ParameterDeclarations::add(std::string_view component, std::span<const ParameterSpec> specs,
                                std::string_view prefix) {
  for (const ParameterSpec& spec : specs) {
    const std::string key = std::string(prefix) + std::string(spec.key);
    auto it = std::find_if(all_.begin(), all_.end(), [&](const Declared& d) { return d.key == key; });
    if (it == all_.end()) {
      all_.push_back({key, spec, {std::string(component)}});
      continue;
    }
    const ParameterSpec& was = it->spec;
    if (was.unit != spec.unit || was.min != spec.min || was.max != spec.max ||
        was.default_value != spec.default_value || was.kind != spec.kind)
      throw std::logic_error("parameter '" + key + "' is declared differently by " + it->used_by.front() + " and " +
                             std::string(component));
    if (std::find(it->used_by.begin(), it->used_by.end(), component) == it->used_by.end())
      it->used_by.emplace_back(component);
  }
}

const ParameterDeclarations::Declared* ParameterDeclarations::find(std::string_view key) const {
  auto it = std::find_if(all_.begin(), all_.end(), [&](const Declared& d) { return d.key == key; });
  return it == all_.end() ? nullptr : &*it;
}

}  // namespace hilsim::models
