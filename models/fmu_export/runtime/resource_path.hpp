// The resources folder an importer names: FMI 2 as a URI
// ("file:///tmp/x/resources", percent-encoded), FMI 3 as a path.
#pragma once

#include <string>

#include "hilsim/fmu_export/package.hpp"

namespace hilsim::fmu_export {

inline std::string resources_path(const char* location) {
  const std::string given = location ? location : "";
  std::string s = given;
  if (s.rfind("file:", 0) != 0) return s;  // a path: as it is
  s = s.substr(5);
  if (s.rfind("//", 0) == 0) {  // file://host/path: only the local host
    const std::size_t slash = s.find('/', 2);
    const std::string host = s.substr(2, slash == std::string::npos ? std::string::npos : slash - 2);
    if (!host.empty() && host != "localhost")
      throw ExportError("the resource location '" + given + "' names the host '" + host + "': only local files are read");
    s = slash == std::string::npos ? "/" : s.substr(slash);
  }
  auto hex = [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); };
  std::string path;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      path += s[i];
      continue;
    }
    if (i + 2 >= s.size() || !hex(s[i + 1]) || !hex(s[i + 2]))
      throw ExportError("the resource location '" + given + "' has a '%' not followed by two hex digits");
    path += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
    i += 2;
  }
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

}  // namespace hilsim::fmu_export
