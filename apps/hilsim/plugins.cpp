#include "plugins.hpp"

#include "hilsim/can_bridge/can_plugin.hpp"
#include "hilsim/logger/logger_plugin.hpp"
#include "hilsim/report/trace_recorder.hpp"

namespace hilsim::app {

std::vector<std::unique_ptr<config::PluginSetup>> plugin_setups() {
  std::vector<std::unique_ptr<config::PluginSetup>> setups;
  setups.push_back(report::trace_setup());
  setups.push_back(can_bridge::plugin_setup());
  setups.push_back(logger::plugin_setup());
  return setups;
}

std::vector<config::PluginSetup*> pointers(const std::vector<std::unique_ptr<config::PluginSetup>>& setups) {
  std::vector<config::PluginSetup*> out;
  for (const auto& s : setups) out.push_back(s.get());
  return out;
}

}  // namespace hilsim::app
