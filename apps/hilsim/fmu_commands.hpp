// The one-FMU commands, for a user who wants to try an FMU as with
// `fmpy simulate`: `hilsim inspect` lists what it has, `hilsim simulate`
// writes the run configuration of one instance in one partition into the
// output folder (simulate.yaml: edit it and run it with `hilsim run`) and
// runs that.
#pragma once

#include <optional>
#include <string>
#include <vector>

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

// Writes <out>/simulate.yaml and returns its path. Throws fmu::FmuError,
// and config::ConfigError for a malformed VAR=VALUE.
std::string write_simulate_config(const SimulateOptions& options);

}  // namespace hilsim::app
