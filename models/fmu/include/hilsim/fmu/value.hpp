// A variable's value as its FMI type holds it, and the conversions between
// that and hilsim's ports, which carry doubles. Every number type of FMI 2
// and 3 and Boolean can be a port: reading one converts exactly (or fails,
// for an Int64 or UInt64 a double cannot hold), writing one refuses a double
// that is no value of the type; a Float32 takes the nearest float, as FMPy
// and other importers do. String and Binary take start values, no ports.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

namespace hilsim::fmu {

// A variable's type as the FMI calls that pass its value name it: FMI 2
// Real is float64, Integer and Enumeration int32; FMI 3 passes an
// Enumeration as int64. other: Clock, and what hilsim does not know.
enum class Type {
  float64, float32, int8, uint8, int16, uint16, int32, uint32, int64, uint64, boolean, string, binary, other
};

// A number or a Boolean: what a port can carry.
bool is_number(Type type);

// A value of a type: Float64 and Float32 (rounded to the float) as double,
// the signed integers as int64, the unsigned as uint64, Boolean as bool,
// String as its text and Binary as its bytes.
using Value = std::variant<double, std::int64_t, std::uint64_t, bool, std::string>;

// `text` as a value of `type` into `out`: a number (an integer type's
// exactly and within its range; "3.0" and "1e3" are integers too), true or
// false (or 1, 0) for Boolean, any text for String, hex digits (two a byte)
// for Binary. Returns "" or what was expected ("an integer in [0, 255]").
std::string read_value(Type type, std::string_view text, Value& out);

// The value as modelDescription.xml writes it and read_value reads it.
std::string to_text(Type type, const Value& value);

// The value as a port's double; none where a double cannot hold it exactly
// (an Int64 or UInt64 beyond 2^53 that falls between two doubles) or it is
// no number (String, Binary).
std::optional<double> port_value(const Value& value);

// What a port's double must be to be a value of `type`, for messages: "an
// integer in [-128, 127]", "a number within +-3.40282347e+38"; "" where
// every double is one (Float64; Boolean, which is true unless 0).
const char* port_range(Type type);
// Whether `x` is a value of the number type `type` (port_range).
bool fits(Type type, double x);

// An FMU's value of the number type T as a port's double into `out`; false
// where a double cannot hold it exactly (a 64-bit integer beyond 2^53).
template <class T>
bool to_port(T value, double& out) {
  out = static_cast<double>(value);
  if constexpr (std::is_integral_v<T> && sizeof(T) == 8) {
    // out may have rounded up to 2^63 (2^64), which T cannot hold: checked before it converts back.
    const bool in_range = std::is_signed_v<T> ? out >= -0x1p63 && out < 0x1p63 : out < 0x1p64;
    return in_range && static_cast<T>(out) == value;
  }
  return true;
}

}  // namespace hilsim::fmu
