// One instance of an FMU behind a version-neutral interface, implemented
// once (fmi_instance.hpp) over each version's functions (fmi2_instance.cpp,
// fmi3_instance.cpp). Set-up throws FmuError; the calls made during a run
// return FMI's status (0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal, the
// same numbers in both versions) and never allocate or throw.
#pragma once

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

// The value references of a group of ports, by type, and where each value
// sits in the group's double vector.
struct Refs {
  std::vector<std::uint32_t> real, integer, boolean;
  std::vector<std::size_t> real_at, integer_at, boolean_at;
};

class Instance {
 public:
  virtual ~Instance() = default;
  // Set-up, off the real-time path (start values go in through
  // set_values before it). Initialisation at t = 0, its event iteration,
  // then continuous time.
  virtual EventResult initialize() = 0;

  // During a run. The last function called, for messages.
  virtual Status set_time(double t_s) = 0;
  virtual Status set_states(std::span<const double> x) = 0;
  virtual Status get_states(std::span<double> x) = 0;
  virtual Status get_nominals(std::span<double> n) = 0;
  virtual Status get_derivatives(std::span<double> dx) = 0;
  virtual Status get_indicators(std::span<double> g) = 0;
  virtual Status set_values(const Refs& refs, std::span<const double> values) = 0;
  virtual Status get_values(const Refs& refs, std::span<double> values) = 0;
  // Event mode, the discrete-state iteration, back to continuous time;
  // `discrete` values (inputs FMI lets change in event mode only) are set
  // on entering it.
  virtual Status event(EventResult& result, const Refs* discrete = nullptr, std::span<const double> values = {}) = 0;
  virtual Status completed_step(bool& enter_event_mode, bool& terminate) = 0;

  const char* last_call = "";
};

// Throws FmuError naming the FMU and the function when instantiation fails.
// `scratch`: the most integer or boolean values one call converts.
std::unique_ptr<Instance> make_fmi2_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch);
std::unique_ptr<Instance> make_fmi3_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch);

using fmi::status_name;  // "fmi2Error" and the like, for messages

}  // namespace hilsim::fmu
