// The end-of-run report: JSON for tools, a readable summary for people.
// Built after the run, off the real-time path.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/run_plugin.hpp"
#include "hilsim/host/host_check.hpp"

namespace hilsim::report {

struct RunRecord {
  const config::RunConfig& config;
  const executive::CoupledSystem& system;
  const executive::RunResult& result;
  executive::MachineContext machine;
  std::vector<host::Finding> host;  // check_host() for the worker CPUs, taken before the run
  const executive::RunPlugins& plugins;  // each adds its section and its summary lines
};

nlohmann::json to_json(const RunRecord& record);
void print_summary(std::ostream& out, const RunRecord& record);

// Each worker's wake latency, execution time and turnaround of every step
// (us), one row per step; throws executive::EnvironmentError naming the path.
void write_step_timing_csv(const std::string& path, const executive::RunResult& result);

// Writes `json` to `path`; throws executive::EnvironmentError naming the path.
void write_json(const std::string& path, const nlohmann::json& json);

}  // namespace hilsim::report
