#include "hilsim/models/parameters.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace hilsim::models {

ParameterSet::ParameterSet(std::string source) : source_(std::move(source)) {}

void ParameterSet::set(std::string key, double value, std::string where, std::string unit, std::string source) {
  entries_[std::move(key)] = Entry{value, std::move(where), false, std::move(unit), std::move(source)};
}

double ParameterSet::get(std::string_view key, double min, double max) const {
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    // A misspelt key is the usual cause: name the closest one nobody used, and where it is.
    std::vector<std::string> unused;
    for (const auto& [k, e] : entries_)
      if (!e.used) unused.push_back(k);
    const std::optional<std::string> near = closest(key, unused);
    throw ParameterError(source_ + ": missing parameter '" + std::string(key) + "'" +
                         (near ? " (" + entries_.find(*near)->second.where + " has '" + *near + "': misspelt?)" : ""));
  }
  const Entry& e = it->second;
  e.used = true;
  if (!(e.value >= min && e.value <= max)) {
    std::ostringstream msg;
    msg << e.where << ": parameter '" << key << "' is " << e.value
        << ", expected a value in [" << min << ", " << max << "]";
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

}  // namespace hilsim::models
