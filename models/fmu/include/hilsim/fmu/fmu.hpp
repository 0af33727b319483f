// An FMI 2.0 or 3.0 model-exchange FMU as hilsim runs it: the .fmu unpacked
// into a folder of its own (removed when the last user lets go of it, also
// after a failure, a stop or SIGTERM), its model description, its binary
// for x86_64-linux loaded with dlopen, and instances of it as subsystems
// (models::Subsystem), each a component or a partition like any other.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "hilsim/fmu/model_description.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::fmu {

struct Library;

class Fmu {
 public:
  // Unpacks, reads the description and loads the binary. Throws FmuError
  // naming the file: missing, not a zip, no modelDescription.xml,
  // malformed XML, co-simulation only, no x86_64-linux binary, a missing
  // function. A file already open in this process is shared, not opened
  // again.
  static std::shared_ptr<Fmu> open(const std::string& path);
  ~Fmu();
  Fmu(const Fmu&) = delete;
  Fmu& operator=(const Fmu&) = delete;

  const std::string& path() const { return path_; }
  const std::string& folder() const { return folder_; }  // where it is unpacked
  const ModelDescription& description() const { return description_; }
  const Library& library() const { return *library_; }

 private:
  Fmu() = default;
  std::string path_, folder_;
  ModelDescription description_;
  std::unique_ptr<Library> library_;
};

// What an instance starts with: start values by variable name, as written
// (read_start_value: numbers, true/false, text, a Binary's hex digits),
// applied before initialisation, also what an input port takes unless a
// run feeds it; and whether its continuous states are also outputs (hilsim
// simulate shows them).
struct InstanceOptions {
  std::map<std::string, std::string> start_values;
  bool states_as_outputs = false;
};

// What FMI 2 FMUs have asked the importer's allocateMemory callback for, in
// this process (the callback carries no instance). What an FMU allocates
// otherwise, and every FMI 3 FMU (FMI 3 has no allocator callback), is out
// of sight: the operator-new counter of the tests cannot see it either.
std::uint64_t fmi2_allocations();

// A subsystem that is one instance of `fmu`, named `instance` (its
// component name), initialised at t = 0; what its logger callback gets is
// its message_log(). Its ports are the FMU's inputs and outputs of number
// types and Boolean (value.hpp), each input's start its start value where a
// double holds it; other inputs keep their start values. Throws FmuError
// naming the FMU, the function and the status for a failure at
// instantiation or initialisation, and for a start value that
// read_start_value refuses.
std::shared_ptr<models::Subsystem> instantiate(std::shared_ptr<Fmu> fmu, const std::string& instance,
                                               const InstanceOptions& options = {});


}  // namespace hilsim::fmu
