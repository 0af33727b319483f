// The run configuration (configs/*.yaml) and the model parameter files it
// names, read and validated before anything starts. Every key is described
// in README.md ("Configuration reference").
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/models/assembly.hpp"

namespace hilsim::config {

// logging.every.<channel>: one record every N steps on that channel.
struct ChannelEvery {
  std::string channel;
  long every_n_steps = 1;
  std::string where;  // "file:line:col" of the key, for the logger's errors
};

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
  executive::Mode mode = executive::Mode::realtime;
  double realtime_factor = 1.0;
  std::string output_dir;  // default: runs/<config file stem>

  // model:
  std::string model_name;
  std::string parameters_file;  // resolved against the config's folder
  std::string layout = "partitioned";  // or "monolithic"

  // executive:
  double communication_step_s = 1e-3;
  executive::Coupling coupling = executive::Coupling::relaxed;
  int priority = 80;
  bool lock_memory = true;
  executive::OverrunPolicy overrun_policy = executive::OverrunPolicy::continue_late;
  long stop_after_n = 0;
  executive::Pacing pacing = executive::Pacing::sleep;
  double spin_margin_us = kDefaultSpinMarginUs;
  int cpu_latency_us = 0;  // -1: no PM QoS request
  // executive.workers, resolved to partition indices in run order
  std::vector<executive::WorkerSetup> workers;

  // solver: (defaults) and partitions: (per-partition overrides), resolved
  // against the assembly into one entry per partition, in run order.
  std::vector<executive::PartitionSetup> partitions;

  // inputs: external input name -> constant value
  std::vector<executive::InputValue> inputs;

  // can:
  bool can_enabled = false;
  std::string can_interface = "vcan0";
  std::string can_bindings_file;  // resolved against the config's folder
  int can_cpu = -1;               // the bridge's I/O thread
  int can_priority = 0;           // default: executive.priority - 1
  long can_queue_ticks = 256;

  // logging:
  bool log_enabled = true;
  std::string log_url;             // "": $LCM_DEFAULT_URL, else run.lcmlog in output_dir
  long log_ring_capacity = 8192;   // records per ring
  double log_drain_period_s = 0.01;
  long log_every = 1;              // every channel's default decimation
  std::vector<ChannelEvery> log_channel_every;
  int log_cpu = -1;
  int log_priority = 0;            // 0: SCHED_OTHER

  // trace:
  long trace_every = 1;  // record outputs every N communication steps
  double trace_start_s = 0.0;  // from this simulated time on

  models::Assembly assembly;

  std::int64_t steps() const;
};

struct Overrides {
  std::optional<double> duration_s;
  std::optional<executive::Mode> mode;
  std::optional<std::string> output_dir;
  std::optional<double> realtime_factor;
  std::optional<std::string> can_interface;
  std::vector<std::string> settings;  // "executive.coupling=strict": any key, as if in the file
};

// Reads, validates and assembles. Throws ConfigError with a message that
// names the file, line, key and what was expected.
RunConfig load_run_config(const std::string& path, const Overrides& overrides = {});

// Reads a parameter file: nested maps whose leaves are
// {value: <number>, unit: <text>, source: <text>}.
models::ParameterSet load_parameters(const std::string& path);

}  // namespace hilsim::config
