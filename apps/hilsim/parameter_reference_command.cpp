// hilsim parameter-reference: every model parameter, printed from the
// components' declarations (docs/parameters.md holds it).
#include <iostream>
#include <sstream>
#include <utility>

#include "command.hpp"
#include "hilsim/models/assembly.hpp"

namespace hilsim::app {

namespace {

std::string shown_range(const models::ParameterSpec& s) {
  std::ostringstream out;
  switch (s.kind) {
    case models::ParameterKind::flag: return "0 or 1";
    case models::ParameterKind::whole: out << "whole, "; break;
    case models::ParameterKind::real: break;
  }
  out << "[" << s.min << ", " << s.max << "]";
  return out.str();
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void print_parameters(std::ostream& out, const std::string& model) {
  out << "### " << model << "\n\n| parameter | unit | range | default | read by | equations |\n|---|---|---|---|---|---|\n";
  const models::ParameterDeclarations declared = models::model_parameters(model);
  for (const auto& d : declared.all()) {
    std::ostringstream fallback;
    if (d.spec.default_value) fallback << *d.spec.default_value;
    out << "| `" << d.key << "` | " << d.spec.unit << " | " << shown_range(d.spec) << " | " << fallback.str() << " | "
        << joined(d.used_by) << " | " << d.spec.source << " |\n";
  }
}

const Registration parameter_reference_command{
    {7, "parameter-reference", "every model parameter with its unit, range, default and source (docs/parameters.md)",
     [](CLI::App&) -> Action {
       return [] {
         bool first = true;
         for (const std::string& model : models::known_models()) {
           if (!std::exchange(first, false)) std::cout << "\n";
           print_parameters(std::cout, model);
         }
         return 0;
       };
     }}};

}  // namespace

}  // namespace hilsim::app
