#include "hilsim/fmu/value.hpp"

#include <cfloat>
#include <charconv>
#include <cmath>
#include <limits>

#include "hilsim/models/number_text.hpp"

namespace hilsim::fmu {

namespace {

// An integer type's range, and how port_range says it.
struct Limits {
  std::int64_t min;
  std::uint64_t max;
  const char* text;
};

template <class T>
constexpr Limits limits_of(const char* text) {
  return {std::numeric_limits<T>::min(), std::numeric_limits<T>::max(), text};
}

std::optional<Limits> integer_limits(Type type) {
  switch (type) {
    case Type::int8: return limits_of<std::int8_t>("an integer in [-128, 127]");
    case Type::uint8: return limits_of<std::uint8_t>("an integer in [0, 255]");
    case Type::int16: return limits_of<std::int16_t>("an integer in [-32768, 32767]");
    case Type::uint16: return limits_of<std::uint16_t>("an integer in [0, 65535]");
    case Type::int32: return limits_of<std::int32_t>("an integer in [-2147483648, 2147483647]");
    case Type::uint32: return limits_of<std::uint32_t>("an integer in [0, 4294967295]");
    case Type::int64: return limits_of<std::int64_t>("an integer in [-9223372036854775808, 9223372036854775807]");
    case Type::uint64: return limits_of<std::uint64_t>("an integer in [0, 18446744073709551615]");
    default: return std::nullopt;
  }
}

// An integral double within the range; its upper end max + 1 as a double is
// exact for every range (2^63 and 2^64 where max itself would round up).
bool within(const Limits& l, double x) {
  return x == std::trunc(x) && x >= static_cast<double>(l.min) && x < static_cast<double>(l.max) + 1.0;
}

// std::from_chars over all of `text`, which may start with a '+' as YAML and XML numbers do.
template <class T>
bool parse(std::string_view text, T& out) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-') text.remove_prefix(1);
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

std::string read_integer(const Limits& l, bool is_signed, std::string_view text, Value& out) {
  const std::string expected = std::string("expected ") + l.text;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  double d = 0;
  if (is_signed && parse(text, i)) {
    if (i < l.min || i > static_cast<std::int64_t>(l.max)) return expected;
    out = i;
  } else if (!is_signed && parse(text, u)) {
    if (u > l.max) return expected;
    out = u;
  } else if (parse(text, d) && within(l, d)) {  // an integer written as a decimal: "3.0", "1e3"
    if (is_signed) out = static_cast<std::int64_t>(d);
    else out = static_cast<std::uint64_t>(d);
  } else {
    return expected;
  }
  return "";
}

std::string read_hex(std::string_view text, Value& out) {
  std::string bytes;
  for (std::size_t i = 0; i + 1 < text.size(); i += 2) {
    unsigned byte = 0;
    const auto [end, ec] = std::from_chars(text.data() + i, text.data() + i + 2, byte, 16);
    if (ec != std::errc() || end != text.data() + i + 2) break;
    bytes.push_back(static_cast<char>(byte));
  }
  if (bytes.size() * 2 != text.size()) return "expected hex digits, two a byte (\"c0ffee\")";
  out = std::move(bytes);
  return "";
}

}  // namespace

bool is_number(Type type) { return type != Type::string && type != Type::binary && type != Type::other; }

std::string read_value(Type type, std::string_view text, Value& out) {
  if (const auto l = integer_limits(type))
    return read_integer(*l, type == Type::int8 || type == Type::int16 || type == Type::int32 || type == Type::int64,
                        text, out);
  switch (type) {
    case Type::float64: {
      double d = 0;
      if (!parse(text, d)) return "expected a number";
      out = d;
      return "";
    }
    case Type::float32: {
      float f = 0;  // read as a float: the float nearest the text, not the one nearest its double
      if (!parse(text, f)) return std::string("expected ") + port_range(type);
      out = static_cast<double>(f);
      return "";
    }
    case Type::boolean:
      if (text != "true" && text != "1" && text != "false" && text != "0") return "expected true or false";
      out = text == "true" || text == "1";
      return "";
    case Type::string: out = std::string(text); return "";
    case Type::binary: return read_hex(text, out);
    default: return "hilsim passes no values of this type";
  }
}

std::string to_text(Type type, const Value& value) {
  if (const auto* d = std::get_if<double>(&value)) {
    if (type != Type::float32) return exact(*d);
    char text[32];  // the shortest text of the float, as FMI writes it ("0.1", not 0.10000000149011612)
    return std::string(text, std::to_chars(text, text + sizeof text, static_cast<float>(*d)).ptr);
  }
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return std::to_string(*u);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  const std::string& s = std::get<std::string>(value);
  if (type != Type::binary) return s;
  static const char digits[] = "0123456789abcdef";
  std::string hex;
  for (const unsigned char c : s) hex += {digits[c >> 4], digits[c & 15]};
  return hex;
}

std::optional<double> port_value(const Value& value) {
  double out = 0;
  if (const auto* d = std::get_if<double>(&value)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&value)) return to_port(*i, out) ? std::optional(out) : std::nullopt;
  if (const auto* u = std::get_if<std::uint64_t>(&value)) return to_port(*u, out) ? std::optional(out) : std::nullopt;
  if (const auto* b = std::get_if<bool>(&value)) return *b ? 1.0 : 0.0;
  return std::nullopt;
}

const char* port_range(Type type) {
  if (const auto l = integer_limits(type)) return l->text;
  return type == Type::float32 ? "a number within +-3.40282347e+38" : "";
}

bool fits(Type type, double x) {
  if (const auto l = integer_limits(type)) return within(*l, x);
  if (type == Type::float32) return !std::isfinite(x) || std::abs(x) <= FLT_MAX;
  return type == Type::float64 || type == Type::boolean;
}

}  // namespace hilsim::fmu
