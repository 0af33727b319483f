// What attaches to a run beside the partitions (libcosim's observers and
// manipulators): the CSV trace, the CAN bridge, the LCM logger, and what
// comes next. A plugin offers any of an observer on worker 0, a per-step
// probe of every worker, events it produces or records, a start and a stop
// around the run, its lines in the run's header and summary, its section of
// report.json and its files in the run folder. The composition root builds
// the plugins and hands them to RunPlugins; nothing else names them.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "hilsim/executive/environment_error.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/run_events.hpp"
#include "hilsim/executive/timing_stats.hpp"

namespace hilsim::executive {

// What the run is, for plugins that record it (the LCM log's run_metadata_t).
struct RunDescription {
  std::string hilsim_version, config_file, model, layout, mode;
  double realtime_factor = 1.0;
  std::int64_t steps = 0;
};

struct PluginStart {
  const Executive& exec;
  const RunDescription& run;
  EventSink* events = nullptr;  // where a producer's events go; null: nowhere
  std::size_t producer = 0;     // its catalog's index in the sink's list
};

class RunPlugin {
 public:
  virtual ~RunPlugin() = default;
  // Its report.json key, the same as its configuration section ("can").
  virtual const char* name() const = 0;

  virtual Observer* observer() { return nullptr; }
  virtual StepProbe* probe() { return nullptr; }
  // What a lock-step run waits on (at most one plugin has it).
  virtual StepGate* gate() { return nullptr; }
  // A producer of events describes them here; a sink records every producer's.
  virtual const EventCatalog* event_catalog() const { return nullptr; }
  virtual EventSink* event_sink() { return nullptr; }

  // Its lines of the header printed before the run ("  CAN on vcan0: ...").
  virtual void describe(std::ostream&) const {}
  virtual void start(const PluginStart&) {}
  virtual void stop(const RunResult&) {}
  // Its section of report.json; null: none.
  virtual nlohmann::json report() const { return nullptr; }
  virtual void print_summary(std::ostream&) const {}
  // Writes its files into the run folder after the run and returns their
  // paths; throws EnvironmentError naming a path it cannot write.
  virtual std::vector<std::string> write_files(const std::string& /*dir*/) const { return {}; }
};

// A run's plugins in the order they were built: a sink after the producers
// it records (it is built with their catalogs()); the producers' events go
// to the first sink. Sinks start first and stop last, so that every
// producer's first and last events reach them.
class RunPlugins {
 public:
  // Null: not enabled, ignored. Throws std::logic_error for a producer of
  // events added after a sink (the sink was built without its catalog).
  void add(std::unique_ptr<RunPlugin> plugin);
  // The catalogs of the producers added so far, in producer order.
  std::vector<EventCatalog> catalogs() const;

  std::vector<Observer*> observers() const;
  std::vector<StepProbe*> probes() const;
  // The one plugin's gate, or null; two gates are a logic_error.
  StepGate* gate() const;
  void start(const Executive& exec, const RunDescription& run);
  void stop(const RunResult& result);

  const std::vector<std::unique_ptr<RunPlugin>>& all() const { return plugins_; }

 private:
  std::vector<std::unique_ptr<RunPlugin>> plugins_;
};

// How the core's figures read in report.json, for the report and the
// plugins' sections alike.
nlohmann::json to_json(const DurationStats& stats);
nlohmann::json to_json(const RtObtained& thread);  // a helper thread's real-time set-up

}  // namespace hilsim::executive
