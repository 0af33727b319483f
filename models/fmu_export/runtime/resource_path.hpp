// The resources folder an importer names as a URI (FMI 2:
// "file:///tmp/x/resources") or a path (FMI 3), as a path.
#pragma once

#include <string>

namespace hilsim::fmu_export {

inline std::string resources_path(const char* location) {
  std::string s = location ? location : "";
  if (s.rfind("file://", 0) == 0) s = s.substr(7);                    // file:///tmp -> /tmp
  else if (s.rfind("file:", 0) == 0) s = s.substr(5);                 // file:/tmp -> /tmp
  if (s.rfind("localhost/", 0) == 0) s = s.substr(9);                 // file://localhost/tmp
  std::string path;
  for (std::size_t i = 0; i < s.size(); ++i) {                          // %20 and the like
    if (s[i] == '%' && i + 2 < s.size()) path += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)), i += 2;
    else path += s[i];
  }
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace hilsim::fmu_export
