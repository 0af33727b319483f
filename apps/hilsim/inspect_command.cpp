// hilsim inspect FMU: what an FMU has (its description, capabilities and
// variables) and what of it hilsim cannot use, and why.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "hilsim/fmu/fmu.hpp"

namespace hilsim::app {

namespace {

void inspect(const std::string& path) {
  const auto f = fmu::Fmu::open(path);
  const fmu::ModelDescription& md = f->description();
  std::cout << path << ": '" << md.model_name << "', FMI " << md.fmi_version << ".0"
            << (md.generation_tool.empty() ? "" : ", made by " + md.generation_tool) << "\n";
  if (!md.description.empty()) std::cout << "  " << md.description << "\n";
  std::cout << "  interfaces: model exchange" << (md.co_simulation ? ", co-simulation" : "")
            << " (modelIdentifier " << md.model_identifier << ")\n"
            << "  " << md.states.size() << " continuous states, " << md.event_indicators << " event indicators, "
            << md.with_causality(fmu::Causality::input).size() << " inputs, " << md.outputs.size() << " outputs, "
            << md.with_causality(fmu::Causality::parameter).size() << " parameters\n"
            << "  completedIntegratorStep " << (md.needs_completed_integrator_step ? "needed" : "not needed")
            << "; " << (md.instantiate_once_per_process ? "one instance per process" : "several instances per process") << "\n";
  if (md.default_stop_s) std::cout << "  default experiment: stop at " << *md.default_stop_s << " s\n";
  // The type as hilsim sees it: an array's dimensions, "(no port)" for what a run cannot connect.
  auto type_of = [](const fmu::Variable& v) {
    return v.type_name + (v.dimensions.empty() ? "" : "[" + v.dimensions + "]") +
           (fmu::why_no_port(v).empty() ? "" : " (no port)");
  };
  // Columns as wide as their longest entry, two spaces beyond it.
  std::size_t name_w = 8, type_w = 4, unit_w = 4;
  for (const fmu::Variable& v : md.variables) {
    name_w = std::max(name_w, v.name.size());
    type_w = std::max(type_w, type_of(v).size());
    unit_w = std::max(unit_w, v.unit.size());
  }
  auto row = [&](const std::string& name, const std::string& causality, const std::string& variability,
                 const std::string& type, const std::string& unit, const std::string& start) {
    std::cout << "  " << std::left << std::setw(static_cast<int>(name_w + 2)) << name << std::setw(21) << causality
              << std::setw(13) << variability << std::setw(static_cast<int>(type_w + 2)) << type
              << std::setw(static_cast<int>(unit_w + 2)) << unit << start << "\n";
  };
  row("variable", "causality", "variability", "type", "unit", "start");
  std::vector<std::string> unusable;
  for (const fmu::Variable& v : md.variables) {
    row(v.name, fmu::to_string(v.causality), fmu::to_string(v.variability), type_of(v), v.unit.empty() ? "-" : v.unit,
        v.start ? fmu::to_text(v.type, *v.start) : "");
    if (const std::string why = fmu::unusable_reason(v); !why.empty()) unusable.push_back(v.name + ": " + why);
  }
  if (!unusable.empty()) {
    std::cout << "  hilsim cannot use " << unusable.size() << (unusable.size() == 1 ? " variable" : " variables")
              << " (a run leaves them as the FMU starts them; only a state among them stops it):\n";
    for (const std::string& u : unusable) std::cout << "    " << u << "\n";
  }
}

const Registration inspect_command{
    {3, "inspect", "an FMU's variables (name, causality, variability, type, unit, start) and capabilities",
     [](CLI::App& cli) -> Action {
       auto path = std::make_shared<std::string>();
       cli.add_option("FMU", *path, "the .fmu file")->required();
       return [path] { return inspect(*path), 0; };
     }}};

}  // namespace

}  // namespace hilsim::app
