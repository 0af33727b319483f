// A run's continuation on disk (`hilsim run --save-state FILE`, read back by
// `run.initial_state: FILE`): what the run was (model, layout, coupling,
// communication step, where it stopped) and each partition's
// PartitionState, as JSON with every number exact (17 significant digits).
#pragma once

#include "hilsim/models/error.hpp"
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hilsim/executive/coupling.hpp"

namespace hilsim::executive {

struct RunState {
  std::string model, layout, coupling;
  double communication_step_s = 0.0;
  std::int64_t steps = 0;  // the steps the saved run did: its models' time went to steps * step
  std::vector<PartitionState> partitions;
};

// A file that is not a hilsim state: the message names the file and what is wrong.
class StateFileError : public ErrorOf<ErrorKind::input> {
 public:
  using ErrorOf::ErrorOf;
};

// Throws EnvironmentError when the file cannot be written.
void write_state(const std::string& path, const RunState& state);
// Throws StateFileError.
RunState read_state(const std::string& path);

}  // namespace hilsim::executive
