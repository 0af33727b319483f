// hilsim run: load -> build -> run -> report. `simulate` runs the
// configuration it writes through the same function.
#pragma once

#include <string>

#include "hilsim/config/run_config.hpp"

namespace hilsim::app {

// Loads CONFIG with its overrides and runs it (or only checks it); the run's
// exit code: 0 completed, 1 ended early. Throws hilsim::Error.
int run_config(const std::string& config_path, const config::Overrides& overrides, const std::string& save_state = "",
               bool check_only = false);

}  // namespace hilsim::app
