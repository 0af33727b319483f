// The FMU commands. For a user who wants to try an FMU as with `fmpy
// simulate`: `hilsim inspect` lists what it has, `hilsim simulate` writes
// the run configuration of one instance in one partition into the output
// folder (simulate.yaml: edit it and run it with `hilsim run`) and runs
// that. `hilsim export-fmu` writes a built-in model, or a partition of it,
// as an FMU for other tools (and for hilsim itself).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hilsim/config/run_config.hpp"

namespace hilsim::fmu {
class Fmu;
}

namespace hilsim::app {

// Prints the FMU's description, capabilities and variables. Throws
// fmu::FmuError.
void inspect(const std::string& fmu_path);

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

// Writes <out>/simulate.yaml. Throws fmu::FmuError, and config::ConfigError
// for a malformed VAR=VALUE.
SimulateRun write_simulate_config(const SimulateOptions& options);

struct ExportOptions {
  std::string config;                  // a run config: its model, parameters and inputs
  std::string model, parameters;       // or these two
  std::vector<std::string> partitions; // empty: the whole model; "*": each partition
  int fmi_version = 2;
  std::string out;                     // the .fmu, or the folder for several
};

// Writes the FMU(s) and prints what each is. Throws config::ConfigError,
// fmu_export::ExportError and models' errors, each naming what is wrong.
void export_fmus(const ExportOptions& options);

}  // namespace hilsim::app
