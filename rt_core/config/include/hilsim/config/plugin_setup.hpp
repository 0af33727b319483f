// A run plugin as the configuration sees it: the section it owns (its
// KeyTable), how it reads that section, and how it is built once the
// coupled system exists. Each plugin's folder provides one; the
// composition root lists them, one line each.
#pragma once

#include <memory>
#include <vector>

#include "hilsim/config/keys.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/run_plugin.hpp"

namespace hilsim::config {

struct RunConfig;

struct BuildContext {
  const RunConfig& run;
  executive::CoupledSystem& system;
  // The event producers built before this plugin, in producer order: what
  // a sink records.
  std::vector<executive::EventCatalog> catalogs;
  // The run's clock, the executive's (not owned); null: CLOCK_MONOTONIC.
  executive::Clock* clock = nullptr;
};

class PluginSetup {
 public:
  virtual ~PluginSetup() = default;
  virtual const KeyTable& keys() const = 0;
  // Reads the plugin's section (made from keys()) and keeps its settings;
  // throws ConfigError. `run` holds every core setting already.
  virtual void read(Section& section, const RunConfig& run) = 0;
  // After read(): what its settings ask that does nothing, "file:line:col: ..." (RunConfig::warnings).
  virtual std::vector<std::string> warnings() const { return {}; }
  // Building it writes into the run folder (the LCM log file): the earlier
  // run's files are cleared before, once every plugin that does not has been
  // built (a run refused at set-up keeps them).
  virtual bool writes_at_build() const { return false; }
  // Null when its settings leave it off. Throws ConfigError or
  // executive::EnvironmentError, each naming what to change.
  virtual std::unique_ptr<executive::RunPlugin> build(const BuildContext& context) const = 0;
};

}  // namespace hilsim::config
