#include "fmu_commands.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <unistd.h>

#include "hilsim/config/run_config.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/environment_error.hpp"
#include "hilsim/fmu/fmu.hpp"
#include "hilsim/fmu_export/package.hpp"
#include "hilsim/report/run_folder.hpp"

namespace hilsim::app {

namespace fs = std::filesystem;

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
  // The type as hilsim sees it: an array's dimensions, "(no port)" for what it cannot exchange.
  auto type_of = [](const fmu::Variable& v) {
    return v.type_name + (v.dimensions.empty() ? "" : "[" + v.dimensions + "]") +
           (fmu::unusable_reason(v).empty() ? "" : " (no port)");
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
    std::ostringstream start;
    if (v.start) start << *v.start;
    row(v.name, fmu::to_string(v.causality), fmu::to_string(v.variability), type_of(v), v.unit.empty() ? "-" : v.unit,
        start.str());
    if (const std::string why = fmu::unusable_reason(v); !why.empty()) unusable.push_back(v.name + ": " + why);
  }
  if (!unusable.empty()) {
    std::cout << "  hilsim cannot use " << unusable.size() << (unusable.size() == 1 ? " variable" : " variables")
              << " (a run needs none of them unless it is an input or a state, or given a value):\n";
    for (const std::string& u : unusable) std::cout << "    " << u << "\n";
  }
}

SimulateRun write_simulate_config(const SimulateOptions& o) {
  const auto f = fmu::Fmu::open(o.fmu);
  const fmu::ModelDescription& md = f->description();
  const std::string name = md.model_identifier;
  const double duration = o.duration_s.value_or(md.default_stop_s.value_or(1.0));
  // 500 rows unless told, a whole number of them in the duration.
  const double interval = o.output_interval_s.value_or(duration / 500.0);
  const double steps = std::round(duration / interval);
  // As `run` asks of its communication step: the run ends at its duration, not a row short of it.
  if (steps < 1 || std::abs(steps * interval - duration) > 1e-9 * duration)
    throw config::ConfigError("--output-interval " + config::exact(interval) + ": the " + config::exact(duration) +
                              " s to simulate (" + (o.duration_s ? "--duration" : "the FMU's stopTime") +
                              ") is not a whole number of output intervals (" + config::exact(duration / interval) +
                              "); give an interval that divides it");
  const bool fixed_step = o.solver == "euler" || o.solver == "rk4" || o.solver == "linearly_implicit_euler";
  const double step = o.step_s.value_or(fixed_step ? interval / 10.0 : interval);
  std::vector<std::string> notes;
  if (step > interval)
    notes.push_back("--step " + config::exact(step) + " s is longer than the output interval: the solver steps at most " +
                    config::exact(interval) + " s (a step never spans two output rows)");

  // Numbers as their shortest round trip (0.006, not 0.0060000000000000001).
  auto number = [](double v) { return YAML::Node(config::exact(v)); };
  YAML::Node params(YAML::NodeType::Map);
  for (const std::string& s : o.start_values) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw config::ConfigError("--set '" + s + "': expected VARIABLE=VALUE");
    const std::string var = s.substr(0, eq), text = s.substr(eq + 1);
    double value = 0;
    if (text == "true" || text == "false") {
      value = text == "true" ? 1 : 0;
    } else {
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (ec != std::errc() || end != text.data() + text.size())
        throw config::ConfigError("--set " + s + ": '" + text + "' is not a number (or true/false)");
    }
    if (const std::string problem = fmu::start_value_problem(md, var, value); !problem.empty())
      throw config::ConfigError("--set " + s + ": " + o.fmu + ": " + problem);
    params[var] = number(value);
  }
  YAML::Node root;
  root["run"]["duration_s"] = number(steps * interval);
  root["run"]["mode"] = o.realtime ? "realtime" : "afap";
  root["run"]["output_dir"] = ".";
  YAML::Node component;
  component["name"] = name;
  component["fmu"] = fs::absolute(o.fmu).lexically_normal().string();
  component["states_as_outputs"] = true;
  if (params.size()) component["parameters"] = params;
  root["model"]["name"] = "system";
  root["model"]["components"].push_back(component);
  root["executive"]["communication_step_s"] = number(interval);
  root["solver"]["method"] = o.solver;
  root["solver"]["step_s"] = number(std::min(step, interval));
  if (o.rtol) root["solver"]["rtol"] = number(*o.rtol), root["solver"]["atol"] = number(*o.rtol);
  // Every input at its start value (or 0), as FMPy does.
  YAML::Node inputs(YAML::NodeType::Map);
  for (std::size_t i : md.with_causality(fmu::Causality::input)) {
    const fmu::Variable& v = md.variables[i];
    if (v.type == fmu::Type::other) continue;
    double value = v.start.value_or(0.0);
    if (params[v.name]) value = params[v.name].as<double>();
    inputs[name + "." + v.name] = number(value);
  }
  if (inputs.size()) root["inputs"] = inputs;
  root["logging"]["enabled"] = false;

  // The keys the options set, again as settings: an error about one names the option, not simulate.yaml.
  config::Overrides overrides;
  auto given = [&](const std::string& key, const YAML::Node& value, const std::string& option) {
    overrides.settings.push_back({key + "=" + value.Scalar(), option, true});
  };
  if (o.duration_s) given("run.duration_s", root["run"]["duration_s"], "--duration " + config::exact(*o.duration_s));
  else if (md.default_stop_s)
    given("run.duration_s", root["run"]["duration_s"],
          "the FMU's stopTime " + config::exact(*md.default_stop_s) + " s (give --duration to simulate another time)");
  if (o.output_interval_s)
    given("executive.communication_step_s", root["executive"]["communication_step_s"],
          "--output-interval " + config::exact(*o.output_interval_s));
  given("solver.method", root["solver"]["method"], "--solver " + o.solver);
  if (o.step_s) given("solver.step_s", root["solver"]["step_s"], "--step " + config::exact(*o.step_s));
  if (o.rtol) {
    given("solver.rtol", root["solver"]["rtol"], "--rtol " + config::exact(*o.rtol));
    given("solver.atol", root["solver"]["atol"], "--rtol " + config::exact(*o.rtol));
  }

  const std::string out = o.out.empty() ? "runs/" + name : o.out;
  report::create_output_folder(out, "choose another with --out");
  const std::string path = (fs::path(out) / "simulate.yaml").string();
  std::ofstream file(path);
  file << "# Written by hilsim simulate " << o.fmu << ": the run it made. Edit it and run it with\n"
       << "# hilsim run " << path << "\n"
       << YAML::Dump(root) << "\n";
  if (!file) throw executive::EnvironmentError("cannot write " + path);
  return {path, f, notes, overrides};
}

namespace {

// The FMU binary is built beside the hilsim executable.
std::string runtime_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path(".") : self.parent_path()) / "hilsim_fmu_runtime.so";
}

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace

void export_fmus(const ExportOptions& o) {
  fmu_export::PartSpec spec;
  if (!o.config.empty()) {
    const config::RunConfig cfg = config::load_core_config(o.config);
    if (cfg.model_name == "system")
      throw config::ConfigError(o.config + ": model 'system' is made of FMUs already; export-fmu exports built-in models");
    spec.model = cfg.model_name;
    spec.parameters = config::load_parameters(cfg.parameters_file);
    for (const auto& in : cfg.inputs) spec.input_starts[in.name] = in.value;
  } else {
    if (o.model.empty() || o.parameters.empty())
      throw config::ConfigError("export-fmu: give --config RUN.yaml, or --model NAME with --parameters FILE");
    spec.model = o.model;
    spec.parameters = config::load_parameters(o.parameters);
  }
  std::vector<std::string> parts = o.partitions;
  if (parts.size() == 1 && parts[0] == "*") parts = fmu_export::ExportedPart::partitions_of(spec.model, spec.parameters);
  if (parts.empty()) parts.push_back("");
  // Several FMUs go into a folder, each named after its part.
  const bool several = parts.size() > 1 || (o.partitions.size() == 1 && o.partitions[0] == "*");
  // Its folder made as --out's are (a missing one is created).
  const fs::path folder = several ? fs::path(o.out) : fs::absolute(o.out).parent_path();
  report::create_output_folder(folder.string(), "choose another with -o");
  for (const std::string& partition : parts) {
    spec.partition = partition;
    const std::string part = partition.empty() ? "monolithic" : partition;
    fmu_export::FmuInfo info;
    info.fmi_version = o.fmi_version;
    info.model_identifier = "hilsim_" + spec.model + "_" + part;
    info.model_name = "hilsim " + spec.model + (partition.empty() ? "" : ", partition " + partition);
    info.description = partition.empty() ? "hilsim's built-in model '" + spec.model + "', whole"
                                         : "partition '" + partition + "' of hilsim's built-in model '" + spec.model + "'";
    info.hilsim_version = HILSIM_VERSION;
    // Another part or other parameters give another token.
    std::ostringstream token;
    token << "{hilsim-" << spec.model << "-" << part << "-" << std::hex
          << fnv1a64(fmu_export::part_resource_text({spec, ""})) << "}";
    info.token = token.str();
    const std::string path = several ? (fs::path(o.out) / (part + ".fmu")).string() : o.out;
    const fmu_export::ExportedPart exported(spec);
    fmu_export::write_fmu(path, exported, spec, info, runtime_path());
    const models::Subsystem& s = exported.system();
    std::cout << path << ": FMI " << o.fmi_version << ".0 model exchange, '" << info.model_name << "': "
              << s.num_states() << " states, " << s.num_event_indicators() << " event indicators, " << s.num_inputs()
              << " inputs, " << s.num_outputs() << " outputs, " << exported.num_parameters() << " parameters\n";
  }
}

}  // namespace hilsim::app
