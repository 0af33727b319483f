// The LCM logger as a run plugin: section `logging:` of the run
// configuration, the logger as every worker's probe and the run's event
// sink, its header line, summary and section of report.json.
#pragma once

#include <memory>

#include "hilsim/config/plugin_setup.hpp"
#include "hilsim/executive/run_plugin.hpp"
#include "hilsim/logger/lcm_logger.hpp"

namespace hilsim::logger {

// The logger as a run plugin: the probe of every worker and the sink of
// every producer's events; its header line, summary and report.json section.
class LoggerPlugin final : public executive::RunPlugin {
 public:
  explicit LoggerPlugin(std::unique_ptr<LcmLogger> logger) : logger_(std::move(logger)) {}

  const char* name() const override { return "logging"; }
  executive::StepProbe* probe() override { return logger_.get(); }
  executive::EventSink* event_sink() override { return logger_.get(); }
  void describe(std::ostream& out) const override;
  void start(const executive::PluginStart& start) override { logger_->start(start.run); }
  void stop(const executive::RunResult& result) override { logger_->stop(result.steps_done); }
  nlohmann::json report() const override;
  void print_summary(std::ostream& out) const override;

 private:
  std::unique_ptr<LcmLogger> logger_;
};

// logging: enabled, url, ring_capacity, drain_period_s, every_n_steps,
// every.<channel>, cpu, priority. Building sizes the rings (a logging.every
// entry that names no channel is a config::ConfigError) and opens the LCM
// URL (LoggerError).
class LoggerSetup final : public config::PluginSetup {
 public:
  const config::KeyTable& keys() const override;
  void read(config::Section& section, const config::RunConfig& run) override;
  bool writes_at_build() const override { return true; }
  std::unique_ptr<executive::RunPlugin> build(const config::BuildContext& context) const override;
  bool enabled() const { return enabled_; }
  const LoggerSettings& settings() const { return settings_; }

 private:
  bool enabled_ = true;
  LoggerSettings settings_;
};

std::unique_ptr<config::PluginSetup> plugin_setup();

}  // namespace hilsim::logger
