// The CAN bridge as a run plugin: section `can:` of the run configuration,
// the bridge on worker 0 as an observer, its events for the run's sink, its
// lines in the header and summary and its section of report.json.
#pragma once

#include <memory>
#include <string>

#include "hilsim/can_bridge/can_bridge.hpp"
#include "hilsim/config/plugin_setup.hpp"
#include "hilsim/executive/run_plugin.hpp"

namespace hilsim::can_bridge {

class CanPlugin final : public executive::RunPlugin {
 public:
  // The run's mode: as fast as possible, frames go out at simulation speed;
  // in lock-step the bridge gates the steps.
  CanPlugin(std::unique_ptr<CanBridge> bridge, executive::Mode mode, double lockstep_timeout_s = 1.0);

  const char* name() const override { return "can"; }
  executive::Observer* observer() override { return bridge_.get(); }
  executive::StepGate* gate() override { return lockstep_ ? bridge_.get() : nullptr; }
  const executive::EventCatalog* event_catalog() const override { return &catalog_; }
  void describe(std::ostream& out) const override;
  void start(const executive::PluginStart& start) override;
  void stop(const executive::RunResult& result) override;
  nlohmann::json report() const override;
  void print_summary(std::ostream& out) const override;

  const CanBridge& bridge() const { return *bridge_; }

 private:
  std::unique_ptr<CanBridge> bridge_;
  executive::EventCatalog catalog_;
  bool afap_, lockstep_;
  double lockstep_timeout_s_;
};

// The `can:` section as read.
struct CanConfig {
  bool enabled = false;
  std::string interface_name;
  std::string bindings_file;  // resolved against the run config's folder
  CanBridgeSettings bridge;
};

// can: enabled, interface, bindings, cpu, priority, queue_ticks,
// lockstep_timeout_s. Building
// reads the bindings (config::ConfigError) and opens the SocketCAN
// interface (CanError, an executive::EnvironmentError).
class CanSetup final : public config::PluginSetup {
 public:
  const config::KeyTable& keys() const override;
  void read(config::Section& section, const config::RunConfig& run) override;
  std::vector<std::string> warnings() const override { return warnings_; }
  std::unique_ptr<executive::RunPlugin> build(const config::BuildContext& context) const override;
  const CanConfig& settings() const { return settings_; }

 private:
  CanConfig settings_;
  std::vector<std::string> warnings_;
};

std::unique_ptr<config::PluginSetup> plugin_setup();

}  // namespace hilsim::can_bridge
