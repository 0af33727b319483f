// A double as the shortest text that reads back as the same double
// (std::to_chars): 0.006, not 0.0060000000000000001. Every file hilsim
// writes a number into for a reader (configs it generates, FMU descriptions
// and resources, messages that quote a value) uses this one.
#pragma once

#include <charconv>
#include <string>

namespace hilsim {

inline std::string exact(double value) {
  char text[32];
  return std::string(text, std::to_chars(text, text + sizeof text, value).ptr);
}

}  // namespace hilsim
