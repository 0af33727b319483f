// One instance of an FMU behind a version-neutral interface: FMI 2 and
// FMI 3 each implement it over their own functions (fmi2_instance.cpp,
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

// A group's values between the port vector and one FMI call per type, over
// the version's buffers: `set_real()` and the like make the call on what
// the buffers hold (set) or fill them (get). Shared by both versions.
template <class Real, class Int, class Bool, class CallReal, class CallInt, class CallBool>
Status set_grouped(const Refs& r, std::span<const double> v, Real* reals, Int* ints, Bool* bools, CallReal set_real,
                   CallInt set_int, CallBool set_bool) {
  Status worst = ok;
  if (!r.real.empty()) {
    for (std::size_t i = 0; i < r.real.size(); ++i) reals[i] = v[r.real_at[i]];
    worst = std::max(worst, set_real());
  }
  if (!r.integer.empty()) {
    for (std::size_t i = 0; i < r.integer.size(); ++i) ints[i] = static_cast<Int>(v[r.integer_at[i]]);
    worst = std::max(worst, set_int());
  }
  if (!r.boolean.empty()) {
    for (std::size_t i = 0; i < r.boolean.size(); ++i) bools[i] = v[r.boolean_at[i]] != 0.0;
    worst = std::max(worst, set_bool());
  }
  return worst;
}

template <class Real, class Int, class Bool, class CallReal, class CallInt, class CallBool>
Status get_grouped(const Refs& r, std::span<double> v, const Real* reals, const Int* ints, const Bool* bools,
                   CallReal get_real, CallInt get_int, CallBool get_bool) {
  Status worst = ok;
  if (!r.real.empty()) {
    worst = std::max(worst, get_real());
    for (std::size_t i = 0; i < r.real.size(); ++i) v[r.real_at[i]] = reals[i];
  }
  if (!r.integer.empty()) {
    worst = std::max(worst, get_int());
    for (std::size_t i = 0; i < r.integer.size(); ++i) v[r.integer_at[i]] = ints[i];
  }
  if (!r.boolean.empty()) {
    worst = std::max(worst, get_bool());
    for (std::size_t i = 0; i < r.boolean.size(); ++i) v[r.boolean_at[i]] = bools[i] ? 1.0 : 0.0;
  }
  return worst;
}

// Throws FmuError naming the FMU and the function when instantiation fails.
// `scratch`: the most integer or boolean values one call converts.
std::unique_ptr<Instance> make_fmi2_instance(const Fmu& fmu, const std::string& name, InstanceLog& log,
                                             std::size_t scratch);
std::unique_ptr<Instance> make_fmi3_instance(const Fmu& fmu, const std::string& name, InstanceLog& log,
                                             std::size_t scratch);

// "fmi2Error" and the like, for messages.
const char* status_name(int fmi_version, int status);

// Puts a message into `log` (the FMU's logger callbacks); never allocates.
void record(InstanceLog& log, int status, const char* category, const char* text);

}  // namespace hilsim::fmu
