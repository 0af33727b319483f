// A `faults:` list as a configuration writes it (faults.hpp has what each
// entry means), read from its YAML: kept apart from faults.hpp so that the
// bridge's run-time headers do not bring in YAML.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hilsim/can_bridge/faults.hpp"
#include "hilsim/config/yaml_schema.hpp"

namespace hilsim::can_bridge {

// Reads a `faults:` list (`list` may be null: none), each entry checked
// against the DBC: signal and frame names (with a did-you-mean), which way
// they go (a `signal:` is one the simulator sends, a `command:` one it
// receives), the kind's parameters; an `input:` against `inputs`, the
// model's external inputs. Throws config::ConfigError naming the file,
// line, key and what was expected (or the `--set` option in `origins` that
// gave the list).
std::vector<Fault> read_faults(const YAML::Node& list, const std::string& file, const std::string& path,
                               const Dbc& dbc, const std::vector<std::string>& inputs,
                               std::shared_ptr<const config::Origins> origins = nullptr);

}  // namespace hilsim::can_bridge
