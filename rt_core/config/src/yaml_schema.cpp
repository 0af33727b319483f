#include "hilsim/config/yaml_schema.hpp"

#include "hilsim/models/error.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hilsim::config {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string location(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

YAML::Node load_yaml_file(const std::string& path) {
  // An ifstream opens a folder and fails only when read, with the C++ library's words.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(path + ": is a folder; expected a YAML file (a run config such as configs/engine_2500rpm.yaml)");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file (does it exist and is it readable?)");
  try {
    return YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw ConfigError(location(path, e.mark) + ": YAML syntax error: " + e.msg);
  }
}

Section::Section(YAML::Node node, std::string file, std::string path, std::shared_ptr<const Origins> origins,
                 const KeyTable* table)
    // An absent section reads as an empty one: yaml-cpp's missing-key nodes
    // throw on most queries, assignment included.
    : node_(node.IsDefined() ? node : YAML::Node(YAML::NodeType::Null)),
      file_(std::move(file)),
      path_(std::move(path)),
      origins_(std::move(origins)),
      table_(table) {
  if (table_)
    for (const Key& k : table_->keys)
      if (!k.is_pattern()) known_.insert(k.name);
  if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(location(file_, node_.Mark()) + ": '" + (path_.empty() ? "<top>" : path_) +
                      "' must be a map of keys to values");
  }
}

std::string Section::key_path(const char* key) const {
  return path_.empty() ? std::string(key) : path_ + "." + key;
}

std::string Section::option_of(const char* key) const {
  if (!origins_) return "";
  // The option that set this key, a key above it (--set 'executive.workers=[...]') or one below
  // it (an unknown partitions.cyl9 made by --set partitions.cyl9.rtol=...).
  const std::string k = key ? key_path(key) : path_;
  auto under = [](const std::string& a, const std::string& b) {  // a is b or below it
    return a.rfind(b, 0) == 0 && (a.size() == b.size() || a[b.size()] == '.' || a[b.size()] == '[');
  };
  for (const auto& [set_key, option] : *origins_)
    if (under(k, set_key) || under(set_key, k)) return option;
  return "";
}

std::string Section::where(const char* key) const {
  if (std::string option = option_of(key); !option.empty()) return option;
  if (key && node_.IsMap()) {
    for (const auto& kv : node_)
      if (kv.first.as<std::string>() == key) return location(file_, kv.first.Mark());
  }
  return location(file_, node_.Mark());
}

void Section::fail(const char* key, const std::string& what) const {
  throw ConfigError(where(key) + ": '" + (key ? key_path(key) : path_) + "': " + what);
}

// Const access throughout: yaml-cpp's non-const operator[] may add the key.
bool Section::has(const char* key) const {
  const YAML::Node& n = node_;
  return n.IsMap() && n[key].IsDefined();
}

YAML::Node Section::value(const char* key) {
  known_.insert(key);
  const YAML::Node& n = node_;
  if (!n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return n[key];
}

double Section::number(const char* key, std::optional<double> fallback, double min, double max) {
  YAML::Node v = value(key);
  std::ostringstream range;
  range << "a number in [" << min << ", " << max << "]";
  if (!v.IsDefined() || v.IsNull()) {
    if (!fallback) fail(key, "missing; expected " + range.str());
    return *fallback;
  }
  double d;
  if (!v.IsScalar() || !YAML::convert<double>::decode(v, d)) fail(key, "expected " + range.str() + ", got '" + YAML::Dump(v) + "'");
  if (!(d >= min && d <= max)) fail(key, "is " + v.Scalar() + ", expected " + range.str());
  return d;
}

long Section::integer(const char* key, std::optional<long> fallback, long min, long max) {
  YAML::Node v = value(key);
  std::string range = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  if (!v.IsDefined() || v.IsNull()) {
    if (!fallback) fail(key, "missing; expected " + range);
    return *fallback;
  }
  long i;
  if (!v.IsScalar() || !YAML::convert<long>::decode(v, i)) fail(key, "expected " + range + ", got '" + YAML::Dump(v) + "'");
  if (i < min || i > max) fail(key, "is " + v.Scalar() + ", expected " + range);
  return i;
}

bool Section::boolean(const char* key, std::optional<bool> fallback) {
  YAML::Node v = value(key);
  if (!v.IsDefined() || v.IsNull()) {
    if (!fallback) fail(key, "missing; expected true or false");
    return *fallback;
  }
  bool b;
  if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) fail(key, "expected true or false, got '" + YAML::Dump(v) + "'");
  return b;
}

std::string Section::string(const char* key, std::optional<std::string> fallback) {
  YAML::Node v = value(key);
  if (!v.IsDefined() || v.IsNull()) {
    if (!fallback) fail(key, "missing; expected a string");
    return *fallback;
  }
  if (!v.IsScalar()) fail(key, "expected a string, got a " + std::string(v.IsMap() ? "map" : "list"));
  return v.Scalar();
}

std::string Section::choice(const char* key, std::optional<std::string> fallback,
                            const std::vector<std::string>& options) {
  std::string s = string(key, fallback);
  if (std::find(options.begin(), options.end(), s) == options.end())
    fail(key, "is '" + s + "', expected one of: " + join(options));
  return s;
}

std::vector<std::string> Section::string_list(const char* key) {
  YAML::Node v = value(key);
  std::vector<std::string> out;
  if (!v.IsDefined() || v.IsNull()) return out;
  if (!v.IsSequence()) fail(key, "expected a list of names, e.g. [a, b]");
  for (const auto& item : v) {
    if (!item.IsScalar()) throw ConfigError(location(file_, item.Mark()) + ": '" + key_path(key) + "': expected a name");
    out.push_back(item.Scalar());
  }
  return out;
}

const Key& Section::declared(const char* key) const {
  if (!table_) throw std::logic_error("'" + key_path(key) + "' is read as a declared key, but its section has no KeyTable");
  return table_->at(key);
}

namespace {
template <class T>
std::optional<T> fallback_of(const Key& k) {
  if (const T* v = std::get_if<T>(&k.fallback)) return *v;
  return std::nullopt;
}
}  // namespace

double Section::number(const char* key) { return number(key, fallback_of<double>(declared(key))); }

double Section::number(const char* key, std::optional<double> fallback) {
  const Key& k = declared(key);
  return number(key, fallback, k.min, k.max);
}

double Section::number_given(const char* key, double value) const {
  const Key& k = declared(key);
  std::ostringstream range;
  range << "a number in [" << k.min << ", " << k.max << "]";
  if (!(value >= k.min && value <= k.max)) fail(key, "is " + exact(value) + ", expected " + range.str());
  return value;
}

long Section::integer(const char* key) { return integer(key, fallback_of<long>(declared(key))); }

long Section::integer(const char* key, std::optional<long> fallback) {
  const Key& k = declared(key);
  return integer(key, fallback, static_cast<long>(k.min), static_cast<long>(k.max));
}

bool Section::boolean(const char* key) { return boolean(key, fallback_of<bool>(declared(key))); }

std::string Section::text(const char* key) { return string(key, fallback_of<std::string>(declared(key))); }

std::string Section::choice(const char* key) { return choice(key, fallback_of<std::string>(declared(key))); }

std::string Section::choice(const char* key, std::optional<std::string> fallback) {
  return choice(key, std::move(fallback), declared(key).options);
}

std::string Section::path(const char* key) { return path(key, fallback_of<std::string>(declared(key))); }

std::string Section::path(const char* key, std::optional<std::string> fallback) {
  declared(key);
  const std::string rel = string(key, std::move(fallback));
  if (rel.empty()) return rel;
  // Written in the file, a path is the file's folder's; given on the command line, the working folder's.
  const std::filesystem::path base = option_of(key).empty() ? std::filesystem::path(file_).parent_path() : "";
  return (base / rel).lexically_normal().string();
}

std::string Section::input_file(const char* key) { return input_file(key, fallback_of<std::string>(declared(key))); }

std::string Section::input_file(const char* key, std::optional<std::string> fallback) {
  const std::string file = path(key, std::move(fallback));
  std::error_code ec;
  if (file.empty() || std::filesystem::is_regular_file(file, ec)) return file;
  const bool folder = std::filesystem::is_directory(file, ec);
  fail(key, "'" + file + (folder ? "' is a folder; expected a file" : "' does not exist") +
                (option_of(key).empty() ? " (a path in a configuration file is relative to the file's folder)"
                                        : " (a path on the command line is relative to the working folder)"));
}

Section Section::section(const KeyTable& table) { return section(table.section.c_str(), table); }

Section Section::section(const char* key, const KeyTable& table) {
  return Section(value(key), file_, key_path(key), origins_, &table);
}

Section Section::section(const char* key) {
  return Section(value(key), file_, key_path(key), origins_);
}

YAML::Node Section::raw(const char* key) { return value(key); }

void Section::allow(const std::string& key) { known_.insert(key); }

void Section::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    std::string k = kv.first.as<std::string>();
    if (known_.count(k)) continue;
    std::vector<std::string> opts(known_.begin(), known_.end());
    throw ConfigError(where(k.c_str()) + ": '" + key_path(k.c_str()) +
                      "': unknown key" + did_you_mean(k, opts) + "; expected one of: " + join(opts));
  }
}

}  // namespace hilsim::config
