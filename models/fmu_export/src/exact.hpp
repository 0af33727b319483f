// A double as text that reads back to the same double (17 significant
// digits): the resource and modelDescription.xml carry exact values.
#pragma once

#include <cstdio>
#include <string>

namespace hilsim::fmu_export {

inline std::string exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

}  // namespace hilsim::fmu_export
