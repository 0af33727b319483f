#include "hilsim/config/keys.hpp"

#include <stdexcept>

#include "hilsim/config/yaml_schema.hpp"

namespace hilsim::config {

Key Key::defaults_to(std::string text) const {
  Key k = *this;
  k.shown_default = std::move(text);
  return k;
}

namespace {

Key declared(std::string name, Key::Type type, std::string doc) {
  Key k;
  k.name = std::move(name);
  k.type = type;
  k.doc = std::move(doc);
  return k;
}

std::string code(const std::string& s) { return "`" + s + "`"; }

std::string shown_fallback(const Key& k) {
  if (!k.shown_default.empty()) return k.shown_default;
  struct Show {
    const Key& k;
    std::string operator()(std::monostate) const { return "required"; }
    std::string operator()(double v) const { return exact(v); }
    std::string operator()(long v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return v.empty() ? "none" : code(v); }
  };
  return std::visit(Show{k}, k.fallback);
}

std::string shown_type(const Key& k) {
  switch (k.type) {
    case Key::Type::number: return "number in [" + exact(k.min) + ", " + exact(k.max) + "]";
    case Key::Type::integer:
      return "integer in [" + std::to_string(static_cast<long>(k.min)) + ", " + std::to_string(static_cast<long>(k.max)) + "]";
    case Key::Type::boolean: return "bool";
    case Key::Type::string: return "string";
    case Key::Type::path: return "path";
    case Key::Type::choice: {
      std::string s;
      for (const auto& o : k.options) s += (s.empty() ? "" : " \\| ") + code(o);
      return s;
    }
    case Key::Type::other: return k.shown_type;
  }
  return "";
}

}  // namespace

Key number(std::string name, std::optional<double> fallback, double min, double max, std::string doc) {
  Key k = declared(std::move(name), Key::Type::number, std::move(doc));
  k.min = min, k.max = max;
  if (fallback) k.fallback = *fallback;
  return k;
}

Key integer(std::string name, std::optional<long> fallback, long min, long max, std::string doc) {
  Key k = declared(std::move(name), Key::Type::integer, std::move(doc));
  k.min = static_cast<double>(min), k.max = static_cast<double>(max);
  if (fallback) k.fallback = *fallback;
  return k;
}

Key boolean(std::string name, bool fallback, std::string doc) {
  Key k = declared(std::move(name), Key::Type::boolean, std::move(doc));
  k.fallback = fallback;
  return k;
}

Key text(std::string name, std::optional<std::string> fallback, std::string doc) {
  Key k = declared(std::move(name), Key::Type::string, std::move(doc));
  if (fallback) k.fallback = *fallback;
  return k;
}

Key path(std::string name, std::optional<std::string> fallback, std::string doc) {
  Key k = text(std::move(name), std::move(fallback), std::move(doc));
  k.type = Key::Type::path;
  return k;
}

Key choice(std::string name, std::optional<std::string> fallback, std::vector<std::string> options, std::string doc) {
  Key k = text(std::move(name), std::move(fallback), std::move(doc));
  k.type = Key::Type::choice;
  k.options = std::move(options);
  return k;
}

Key other(std::string name, std::string shown_type, std::string shown_default, std::string doc) {
  Key k = declared(std::move(name), Key::Type::other, std::move(doc));
  k.shown_type = std::move(shown_type);
  k.shown_default = std::move(shown_default);
  return k;
}

const Key& KeyTable::at(const std::string& name) const {
  for (const auto& k : keys)
    if (k.name == name) return k;
  throw std::logic_error("configuration key '" + section + "." + name + "' is read but not declared in its KeyTable");
}

void print_reference(std::ostream& out, const std::vector<const KeyTable*>& tables) {
  out << "| key | type, default | meaning |\n|---|---|---|\n";
  for (const KeyTable* t : tables)
    for (const Key& k : t->keys) {
      const std::string type = shown_type(k);
      out << "| " << code(t->section + "." + k.name) << " | " << (type.empty() ? "" : type + ", ") << shown_fallback(k)
          << " | " << k.doc << " |\n";
    }
}

}  // namespace hilsim::config
