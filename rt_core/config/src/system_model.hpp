// model.name: system, a model built in the run config from components
// (each an FMU or a built-in part) and the connections between their
// ports, grouped into partitions.
#pragma once

#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/models/assembly.hpp"

namespace hilsim::config {

// Reads model.components, model.connections and model.partitions of
// `model`. Every error names the file, line and key, and for an FMU its
// file and the variable, with a did-you-mean.
models::Model read_system_model(Section& model);

}  // namespace hilsim::config
