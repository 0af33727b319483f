// Reading YAML against a schema with errors a user can act on: every
// message names the file, line and column, the dotted key, and what was
// expected. A Section consumes the keys it knows; finish() rejects the rest.
// A section of declared keys (a KeyTable, keys.hpp) reads each with the
// accessors that take only the key: type, default and range are its
// declaration's.
#pragma once

#include "hilsim/models/error.hpp"
#include "hilsim/models/number_text.hpp"
#include <yaml-cpp/yaml.h>

#include "hilsim/config/keys.hpp"

#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilsim::config {

// Bad configuration. The message is complete ("file:line:col: ...").
class ConfigError : public ErrorOf<ErrorKind::configuration> {
 public:
  using ErrorOf::ErrorOf;
};

// Loads a YAML file; unreadable files and syntax errors become ConfigError.
YAML::Node load_yaml_file(const std::string& path);

// Where a key's value came from when not from the file: dotted key ->
// the command-line option that set it ("--set solver.method=cvode_bdff").
using Origins = std::map<std::string, std::string>;

class Section {
 public:
  // `node` must be a map (or null, read as an empty map). Errors about a key
  // in `origins` (or below one) name that option instead of the file.
  Section(YAML::Node node, std::string file, std::string path, std::shared_ptr<const Origins> origins = nullptr,
          const KeyTable* table = nullptr);

  bool has(const char* key) const;

  // Declared keys (this section was made from a KeyTable). A second argument
  // replaces the declared default where it derives from other keys
  // (std::nullopt: required here).
  double number(const char* key);
  double number(const char* key, std::optional<double> fallback);
  long integer(const char* key);
  long integer(const char* key, std::optional<long> fallback);
  bool boolean(const char* key);
  std::string text(const char* key);
  std::string choice(const char* key);
  std::string choice(const char* key, std::optional<std::string> fallback);
  std::string path(const char* key);  // resolved against the file's folder; "" stays ""
  std::string path(const char* key, std::optional<std::string> fallback);
  // A path() of a file to read: refused, naming the key, when no file is there.
  std::string input_file(const char* key);
  std::string input_file(const char* key, std::optional<std::string> fallback);
  // The section `table.section` (or `key`) below this one, its keys
  // declared by `table`.
  Section section(const KeyTable& table);
  Section section(const char* key, const KeyTable& table);

  // A value given for a declared key elsewhere than in the file (an option
  // such as --duration, named in origins): checked against the key's range.
  double number_given(const char* key, double value) const;

  // Undeclared keys: type, default and range given here.
  double number(const char* key, std::optional<double> fallback, double min, double max);
  long integer(const char* key, std::optional<long> fallback, long min, long max);
  bool boolean(const char* key, std::optional<bool> fallback);
  std::string string(const char* key, std::optional<std::string> fallback);
  std::string choice(const char* key, std::optional<std::string> fallback,
                     const std::vector<std::string>& options);
  std::vector<std::string> string_list(const char* key);  // absent -> empty
  Section section(const char* key);                     // absent -> empty
  // The raw node of `key` (marked as known); for maps whose keys are data.
  YAML::Node raw(const char* key);

  // Marks `key` as one this section may have, for a section whose keys are
  // names (partitions.<name>) that finish() then offers in its error.
  void allow(const std::string& key);
  // Throws for the first key that no accessor asked for.
  void finish() const;

  // "file:line:col" of `key` (or of this section when key is null).
  std::string where(const char* key = nullptr) const;
  std::string key_path(const char* key) const;
  const std::string& file() const { return file_; }
  const std::shared_ptr<const Origins>& origins() const { return origins_; }
  const YAML::Node& node() const { return node_; }

  [[noreturn]] void fail(const char* key, const std::string& what) const;

 private:
  YAML::Node value(const char* key);
  const Key& declared(const char* key) const;
  std::string option_of(const char* key) const;  // the option that set the key, "" when the file did

  YAML::Node node_;
  std::string file_, path_;
  std::shared_ptr<const Origins> origins_;
  const KeyTable* table_ = nullptr;
  std::set<std::string> known_;
};


// "a, b, c"
std::string join(const std::vector<std::string>& items);

// A number with the digits that tell it apart (hilsim::exact, number_text.hpp).
using hilsim::exact;

// "file:line:col" of a node (yaml-cpp counts from 0; people count from 1).
std::string location(const std::string& file, const YAML::Mark& mark);

}  // namespace hilsim::config
