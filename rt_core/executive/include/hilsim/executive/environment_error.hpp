// The machine cannot carry the run as configured: no such CAN interface, an
// unwritable log or run folder. The composition root maps it to exit code 3
// (bad configuration, config::ConfigError, to 2).
#pragma once

#include "hilsim/models/error.hpp"
#include <stdexcept>

namespace hilsim::executive {

class EnvironmentError : public ErrorOf<ErrorKind::environment> {
 public:
  using ErrorOf::ErrorOf;
};

}  // namespace hilsim::executive
