// The part's spec as a line-based text the FMU's binary reads without a
// YAML or XML parser (it links nothing but the C++ runtime): one
// "key value..." per line.
#include <cstdio>
#include <sstream>

#include "hilsim/models/number_text.hpp"
#include "hilsim/fmu_export/package.hpp"

namespace hilsim::fmu_export {

namespace {

}  // namespace

std::string part_resource_text(const PartResource& r) {
  std::ostringstream out;
  out << "hilsim-part 1\n"
      << "token " << r.token << "\n"
      << "model " << r.spec.model << "\n"
      << "partition " << (r.spec.partition.empty() ? "-" : r.spec.partition) << "\n";
  for (const auto& [name, value] : r.spec.input_starts) out << "input " << name << " " << exact(value) << "\n";
  for (const auto& [key, e] : r.spec.parameters.entries())
    out << "parameter " << key << " " << exact(e.value) << " " << e.unit << "\n";
  return out.str();
}

PartResource read_part_resource(const std::string& text, const std::string& file) {
  PartResource r;
  r.spec.parameters = models::ParameterSet(file);
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = file + ":" + std::to_string(n);
    std::istringstream words(line);
    std::string key, name;
    words >> key;
    auto fail = [&](const std::string& what) { throw ExportError(where + ": " + what + " in '" + line + "'"); };
    if (key.empty()) continue;
    if (!header) {
      int version = 0;
      if (key != "hilsim-part" || !(words >> version) || version != 1) fail("expected 'hilsim-part 1' first");
      header = true;
    } else if (key == "token") {
      if (!(words >> r.token)) fail("expected a token");
    } else if (key == "model") {
      if (!(words >> r.spec.model)) fail("expected a model name");
    } else if (key == "partition") {
      if (!(words >> r.spec.partition)) fail("expected a partition name or '-'");
      if (r.spec.partition == "-") r.spec.partition.clear();
    } else if (key == "input" || key == "parameter") {
      double value = 0.0;
      std::string unit;
      if (!(words >> name >> value)) fail("expected a name and a number");
      if (key == "input") r.spec.input_starts[name] = value;
      else std::getline(words >> std::ws, unit), r.spec.parameters.set(name, value, where, unit);
    } else {
      fail("unknown key '" + key + "'");
    }
  }
  if (!header || r.spec.model.empty()) throw ExportError(file + ": not a hilsim part (no 'hilsim-part 1' and model lines)");
  return r;
}

}  // namespace hilsim::fmu_export
