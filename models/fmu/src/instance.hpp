// One instance of an FMU behind a version-neutral interface, implemented
// once (fmi_instance.hpp) over each version's functions (fmi2_instance.cpp,
// fmi3_instance.cpp). Set-up throws FmuError; the calls made during a run
// return FMI's status (0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, the
// same numbers in both versions) and never allocate or throw.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hilsim/fmu/fmu.hpp"
#include "hilsim/models/fmi_dialect.hpp"

namespace hilsim::fmu {

enum Status : int { ok = 0, warning = 1, discard = 2, error = 3, fatal = 4 };

struct EventResult {
  bool states_changed = false, terminate = false;
  double next_time_s = models::kNoEvent;
};

// A group of ports, by type: their value references, where each value sits
// in the group's double vector, and their variables (for messages).
struct Refs {
  struct OfType {
    Type type;
    std::vector<std::uint32_t> vr;
    std::vector<std::size_t> at;
    std::vector<const Variable*> variables;
  };
  std::vector<OfType> types;  // each type once

  // `v`, of a number type, as the group's value `at`.
  void add(const Variable& v, std::size_t at) {
    auto it = std::find_if(types.begin(), types.end(), [&](const OfType& t) { return t.type == v.type; });
    if (it == types.end()) {
      types.push_back({v.type, {}, {}, {}});
      it = types.end() - 1;
    }
    it->vr.push_back(v.value_reference), it->at.push_back(at), it->variables.push_back(&v);
  }
};

class Instance {
 public:
  virtual ~Instance() = default;
  // Set-up, off the real-time path: a start value, of any type hilsim
  // passes (read_start_value), before initialize(); initialisation at
  // t = 0, its event iteration, then continuous time.
  virtual Status set_start(const Variable& v, const Value& value) = 0;
  virtual EventResult initialize() = 0;

  // During a run. The last function called, for messages.
  virtual Status set_time(double t_s) = 0;
  virtual Status set_states(std::span<const double> x) = 0;
  virtual Status get_states(std::span<double> x) = 0;
  virtual Status get_nominals(std::span<double> n) = 0;
  virtual Status get_derivatives(std::span<double> dx) = 0;
  virtual Status get_indicators(std::span<double> g) = 0;
  // Inputs from ports and outputs to them; a value the conversion refuses
  // (value.hpp: an input's double no value of its type, an output's 64-bit
  // integer no double holds) fails the call, `refusal` saying why.
  virtual Status set_values(const Refs& refs, std::span<const double> values) = 0;
  virtual Status get_values(const Refs& refs, std::span<double> values) = 0;
  // Event mode, the discrete-state iteration, back to continuous time;
  // `discrete` values (inputs FMI lets change in event mode only) are set
  // on entering it.
  virtual Status event(EventResult& result, const Refs* discrete = nullptr, std::span<const double> values = {}) = 0;
  virtual Status completed_step(bool& enter_event_mode, bool& terminate) = 0;

  const char* last_call = "";
  char refusal[256] = {};
};

// Throws FmuError naming the FMU and the function when instantiation fails.
// `scratch`: the most values of one type one call passes.
std::unique_ptr<Instance> make_fmi2_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch);
std::unique_ptr<Instance> make_fmi3_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch);

using fmi::status_name;  // "fmi2Error" and the like, for messages

}  // namespace hilsim::fmu
