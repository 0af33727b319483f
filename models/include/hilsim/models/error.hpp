// hilsim's errors, at the bottom of the layers so that every part shares
// them: one base that says which kind of failure it is, from which the
// command line takes the exit code and the first words of its message in
// one table (apps/hilsim), and the one "did you mean" every message that
// offers the closest name uses.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace hilsim {

// What the user has to change: the configuration (a file or an option),
// another input (an FMU, a parameter file, a saved state), or the machine
// (a folder that cannot be written, no SocketCAN, a missing binary).
enum class ErrorKind { configuration, input, environment };

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  ErrorKind kind() const noexcept { return kind_; }

 private:
  ErrorKind kind_;
};

// The named errors each part throws derive from this, fixing their kind.
template <ErrorKind Kind>
class ErrorOf : public Error {
 public:
  explicit ErrorOf(const std::string& what) : Error(Kind, what) {}
};

// Levenshtein distance between two names.
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate within two edits of `name` (the first of the closest), if any.
std::optional<std::string> closest(std::string_view name, const std::vector<std::string>& candidates);
// " (did you mean 'x'?)" for closest(name, candidates), "" when none is that close.
std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace hilsim
