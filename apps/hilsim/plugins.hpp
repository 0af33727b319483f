// The run plugins of hilsim, in build order: producers before the sinks
// that record their events. Adding a plugin is one line in plugins.cpp.
#pragma once

#include <memory>
#include <vector>

#include "hilsim/config/plugin_setup.hpp"

namespace hilsim::app {

std::vector<std::unique_ptr<config::PluginSetup>> plugin_setups();

// Plain pointers to `setups`, as load_run_config takes them.
std::vector<config::PluginSetup*> pointers(const std::vector<std::unique_ptr<config::PluginSetup>>& setups);

}  // namespace hilsim::app
