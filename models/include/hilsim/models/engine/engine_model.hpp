// The 2.0 L turbocharged 4-cylinder PFI SI engine as a Model: components
// `airpath`, `crankshaft`, `friction`, `sensors` and `cyl1`..`cyl4`, their
// connections, and the seed paper's partitioning (section 5.4): one
// `airpath` partition (airpath, crankshaft, friction, sensors) and one per
// cylinder. The monolithic reference is the same model in one partition.
#pragma once

#include "hilsim/models/assembly.hpp"

namespace hilsim::models::engine {

inline constexpr std::size_t kCylinders = 4;

Model make_engine(const ParameterSet& params);
// Every parameter make_engine reads, as its components declare them.
ParameterDeclarations engine_parameters();

}  // namespace hilsim::models::engine
