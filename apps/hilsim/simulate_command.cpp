// hilsim simulate FMU: for a user who wants to try an FMU as with `fmpy
// simulate`. It writes the run configuration of one instance in one
// partition into the output folder (simulate.yaml: edit it and run it with
// `hilsim run`) and runs that, its options given to the run as the settings
// they made, so that an error names the option, not the file.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "hilsim/config/run_config.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/fmu/fmu.hpp"
#include "hilsim/report/run_folder.hpp"
#include "hilsim/solvers/integrator.hpp"
#include "run_command.hpp"

namespace hilsim::app {

namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string fmu;
  std::optional<double> duration_s, step_s, output_interval_s, rtol;
  std::string solver = "cvode_bdf";
  std::vector<std::string> start_values;  // VAR=VALUE
  std::string out;                        // default: runs/<model identifier>
  bool realtime = false;
};

// The run simulate makes: its configuration, and the FMU it read, kept open
// so that the run shares it (fmu::Fmu::open) instead of unpacking it again.
struct SimulateRun {
  std::string config;
  std::shared_ptr<const fmu::Fmu> fmu;
  std::vector<std::string> notes;  // what it made of the options other than as given, for stdout
  config::Overrides overrides;     // the keys its options set, so that their errors name the option
};

// Writes <out>/simulate.yaml. Throws hilsim::Error.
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
    const std::string var = s.substr(0, eq);
    fmu::Value value;
    if (const std::string problem = fmu::read_start_value(md, var, s.substr(eq + 1), value); !problem.empty())
      throw config::ConfigError("--set " + s + ": " + o.fmu + ": " + problem);
    params[var] = fmu::to_text(md.variables[md.find(var)].type, value);  // as the FMU writes it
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
  // Inputs keep their start values (the port's start); one the FMU gives none starts at 0.
  YAML::Node inputs(YAML::NodeType::Map);
  for (std::size_t i : md.with_causality(fmu::Causality::input)) {
    const fmu::Variable& v = md.variables[i];
    if (fmu::why_no_port(v).empty() && !v.start && !params[v.name]) inputs[name + "." + v.name] = number(0.0);
  }
  if (inputs.size()) root["inputs"] = inputs;
  root["trace"]["column_names"] = "port_unit";  // <instance>.<variable> [unit], as the FMU names them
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

const Registration simulate_command{
    {5, "simulate",
     "one FMU (FMI 2.0/3.0 model exchange) as one partition, like fmpy simulate: writes the run configuration "
     "(simulate.yaml) into the output folder and runs it",
     [](CLI::App& cli) -> Action {
       struct Parsed {
         SimulateOptions options;
         double duration = 0, step = 0, interval = 0, rtol = 0;
         std::string mode = "afap";
       };
       auto p = std::make_shared<Parsed>();
       cli.add_option("FMU", p->options.fmu, "the .fmu file")->required();
       cli.add_option("--duration", p->duration, "simulated seconds (default: the FMU's stopTime, else 1)")->check(seconds());
       cli.add_option("--output-interval", p->interval,
                      "seconds between output rows, the communication step (default: duration / 500)")
           ->check(seconds());
       cli.add_option("--step", p->step,
                      "solver step, or CVODE's longest (default: the output interval; fixed-step methods a tenth of it)")
           ->check(seconds());
       cli.add_option("--solver", p->options.solver,
                      config::join(solvers::known_methods()) + " (default " + p->options.solver + ")");
       const config::Key& rtol = config::core_key("solver", "rtol");
       cli.add_option("--rtol", p->rtol, "CVODE's relative tolerance (default 1e-4)")->check(CLI::Range(rtol.min, rtol.max));
       cli.add_option("--set", p->options.start_values, "VARIABLE=VALUE: a start value of a parameter, input or state");
       // run.mode's names but lock-step, which needs a controller on CAN that a lone FMU has not.
       std::vector<std::string> modes = config::core_key("run", "mode").options;
       std::erase(modes, executive::to_string(executive::Mode::lockstep));
       cli.add_option("--mode", p->mode, config::join(modes) + " (default afap)")->check(CLI::IsMember(modes));
       cli.add_option("--out", p->options.out, "output folder (default runs/<modelIdentifier>)");
       return [p, &cli] {
         SimulateOptions& o = p->options;
         if (cli.count("--duration")) o.duration_s = p->duration;
         if (cli.count("--step")) o.step_s = p->step;
         if (cli.count("--output-interval")) o.output_interval_s = p->interval;
         if (cli.count("--rtol")) o.rtol = p->rtol;
         o.realtime = executive::mode_named(p->mode) == executive::Mode::realtime;
         const SimulateRun simulate = write_simulate_config(o);
         for (const std::string& note : simulate.notes) std::cout << "hilsim simulate: " << note << "\n";
         return run_config(simulate.config, simulate.overrides);
       };
     }}};

}  // namespace

}  // namespace hilsim::app
