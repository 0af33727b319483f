// The machine cannot carry the run as configured: no such CAN interface, an
// unwritable log or run folder. The composition root maps it to exit code 3
// (bad configuration, config::ConfigError, to 2).
#pragma once

#include <stdexcept>

namespace hilsim::executive {

class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hilsim::executive
