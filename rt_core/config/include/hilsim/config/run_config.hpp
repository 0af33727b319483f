// The run configuration (configs/*.yaml) and the model parameter files it
// names, read and validated before anything starts: the core's sections
// here, each run plugin's by its PluginSetup. Every key is declared once
// (KeyTable); docs/configuration.md's reference is printed from the
// declarations (`hilsim config-reference`).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hilsim/config/keys.hpp"
#include "hilsim/config/plugin_setup.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/models/assembly.hpp"

namespace hilsim::config {

// executive.spin_margin_us's default: above the wake latency that sleeping
// to a release reaches with the CPU latency request held on the development
// VM (p99.9 92-110 us at 50-100 us periods, bench/results.md), so that
// hybrid pacing is polling by the release on such a host; measure a bench
// host's with bench/wake_latency_vs_cyclictest.py.
inline constexpr double kDefaultSpinMarginUs = 150.0;

struct RunConfig {
  std::string file;  // the run config's path

  // run:
  double duration_s = 3.0;
  std::string output_dir;  // default: runs/<config file stem>
  std::string initial_state;  // a saved run's state file, or "" (resolved against the config's folder)
  std::string initial_state_where;  // "file:line:col" of the key, for errors about the file

  // model:
  std::string model_name;
  std::string parameters_file;  // resolved against the config's folder
  std::string layout = "partitioned";  // or "monolithic"

  // executive: and run.mode, run.realtime_factor, as the executive takes
  // them (workers resolved to partition indices in run order, steps from
  // the duration).
  double communication_step_s = 1e-3;
  executive::Coupling coupling = executive::Coupling::relaxed;
  executive::InputHold input_hold = executive::InputHold::zero;
  int priority = 80;  // every worker's; the plugins' threads default below it
  executive::ClockChoice clock = executive::ClockChoice::automatic;  // made at build (make_clock)
  executive::ExecutiveSettings executive;

  // solver: (defaults) and partitions: (per-partition overrides), resolved
  // against the assembly into one entry per partition, in run order.
  std::vector<executive::PartitionSetup> partitions;

  // inputs: external input name -> constant value
  std::vector<executive::InputValue> inputs;

  models::Assembly assembly;

  // What the configuration asks that does nothing (a CVODE tolerance on an
  // RK4 partition, a CAN interface with the bridge off): "file:line:col: ...".
  std::vector<std::string> warnings;

  std::int64_t steps() const;
};

// A key's value given on the command line, written into the file's tree
// before it is read, so it is checked like one in the file; its errors name
// `option`.
struct Assignment {
  std::string key_value;  // "executive.coupling=strict"
  std::string option;     // "--set executive.coupling=strict", "--can-interface can0"
  bool text = false;      // the value is a string as given, not YAML (an interface name)
};

struct Overrides {
  std::optional<double> duration_s;
  std::optional<executive::Mode> mode;
  std::optional<std::string> output_dir;  // --out: relative to the working folder
  std::optional<double> realtime_factor;
  std::vector<Assignment> settings;
};

// The declarations of the core's sections (run, model, executive, solver,
// partitions, inputs), in reference order. The core builds without YAML,
// so its keys are declared here, beside their reader.
std::vector<const KeyTable*> core_keys();
// The declaration of the core's `section.name` (for the command line's
// choices and ranges); throws std::logic_error for an undeclared one.
const Key& core_key(const std::string& section, const std::string& name);

// Reads, validates and assembles the core's sections, then each plugin's
// (plugins keep what they read). Throws ConfigError with a message that
// names the file, line, key and what was expected.
RunConfig load_run_config(const std::string& path, const Overrides& overrides = {},
                          const std::vector<PluginSetup*>& plugins = {});

// The core's sections only, for tools that need the model and the executive
// but none of the plugins (benchmarks, test cells): the other sections are
// left unread, so a mistake in them is not found here (hilsim's own load
// finds it).
RunConfig load_core_config(const std::string& path, const Overrides& overrides = {});

// Reads a parameter file: nested maps whose leaves are
// {value: <number>, unit: <text>, source: <text>}.
models::ParameterSet load_parameters(const std::string& path);

}  // namespace hilsim::config
