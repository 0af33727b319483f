// Each configuration key declared once, beside the code that reads it: its
// name, type, default, range and a one-line doc. A Section given a KeyTable
// reads every value against its declaration (the errors' "expected ..." come
// from it, and an undeclared key is refused), and `hilsim config-reference`
// prints docs/configuration.md's configuration reference from the tables.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <variant>
#include <vector>

namespace hilsim::config {

struct Key {
  enum class Type { number, integer, boolean, string, path, choice, other };
  std::string name;  // within its section; "<name>.<key>": a pattern, documented only
  Type type = Type::other;
  double min = 0, max = 0;           // number, integer
  std::vector<std::string> options;  // choice
  // The default; monostate: required.
  std::variant<std::monostate, double, long, bool, std::string> fallback;
  std::string shown_type;     // other: how the reference writes its type
  std::string shown_default;  // instead of `fallback` where the default is derived
  std::string doc;

  // The same key with its default written as `text` (derived from other keys).
  Key defaults_to(std::string text) const;
  bool is_pattern() const { return !name.empty() && name[0] == '<'; }
};

Key number(std::string name, std::optional<double> fallback, double min, double max, std::string doc);
Key integer(std::string name, std::optional<long> fallback, long min, long max, std::string doc);
Key boolean(std::string name, bool fallback, std::string doc);
Key text(std::string name, std::optional<std::string> fallback, std::string doc);
// Relative to the config file's folder; "" stays "".
Key path(std::string name, std::optional<std::string> fallback, std::string doc);
Key choice(std::string name, std::optional<std::string> fallback, std::vector<std::string> options, std::string doc);
// A list or map that its part reads itself (executive.workers, inputs).
Key other(std::string name, std::string shown_type, std::string shown_default, std::string doc);

struct KeyTable {
  std::string section;  // "can"
  std::vector<Key> keys;
  // Throws std::logic_error for a name not declared: reading one is a bug.
  const Key& at(const std::string& name) const;
};

// The configuration reference (docs/configuration.md): one row per key, "| `section.key` |
// type, default | doc |", tables in the order given.
void print_reference(std::ostream& out, const std::vector<const KeyTable*>& tables);

}  // namespace hilsim::config
