#include "hilsim/models/parameters.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace hilsim::models {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

ParameterSet::ParameterSet(std::string source) : source_(std::move(source)) {}

void ParameterSet::set(std::string key, double value, std::string where, std::string unit, std::string source) {
  entries_[std::move(key)] = Entry{value, std::move(where), false, std::move(unit), std::move(source)};
}

double ParameterSet::get(std::string_view key, double min, double max) const {
  auto it = entries_.find(key);
  if (it == entries_.end()) {
    // A misspelt key is the usual cause: name the closest one nobody used.
    std::string hint;
    std::size_t best = 4;
    for (const auto& [k, e] : entries_) {
      const std::size_t d = edit_distance(k, key);
      if (!e.used && d < best) best = d, hint = " (" + e.where + " has '" + k + "': misspelt?)";
    }
    throw ParameterError(source_ + ": missing parameter '" + std::string(key) + "'" + hint);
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
