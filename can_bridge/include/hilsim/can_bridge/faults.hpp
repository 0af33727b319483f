// Fault insertion on the bus (a HIL bench's failure-insertion unit): what
// the ECU reads lies, frames go missing or arrive broken, commands do not
// reach the actuators. Each fault acts from `at_s` to `until_s` of the
// run's simulated time and is applied by the fault injector
// (fault_injector.hpp) on the CAN bridge's I/O thread at
// the tick it counts at, so a run with faults is the same in real time and
// in lock-step (identical bytes there) and nothing is added to the workers'
// periodic path.
//
//   {at_s: 5, until_s: 6, signal: Lambda, kind: stuck, value: 0.85}
//   {at_s: 5, frame: ENG_Intake, kind: delay, cycles: 3}
//   {at_s: 5, frame: ECU_Fuel, kind: drop}               # a command frame lost
//   {at_s: 5, command: ThrottleCmd, kind: stuck}          # jammed where it is
//   {at_s: 5, input: cyl2.misfire, kind: stuck, value: 1}  # the plant: no combustion
//
// A `frame:` is any of the DBC's: one the simulator sends is broken on its
// way out, one it receives (an ECU's commands) on its way in, before the
// bridge checks it, so that its timeout, checksum and counter checks see
// what the fault made of it. Signals are the DBC's, in its units; a
// transmitted signal's fault acts on the value before the range clamp, so
// `out_of_range` is the one way past it. An `input:` is any external input
// of the model the ECU does not command, in the model's units: the plant's
// fault inputs (a misfire, a clogged injector, a boost leak) or a constant
// of the run config.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hilsim/can_bridge/dbc.hpp"

namespace hilsim::can_bridge {

enum class FaultTarget : std::uint8_t { signal, frame, command, input };

enum class FaultKind : std::uint8_t {
  // transmitted signals (what the ECU reads), received commands, model inputs
  stuck,         // at `value`; without one, at the last value before the fault
  offset,        // + `offset`
  gain,          // * `gain`
  // transmitted signals and model inputs
  drift,         // + `rate` per second since the fault's start (a sensor drifting, a growing leak)
  // transmitted signals only
  noise,         // + N(0, `sigma`), seeded: the same draws every run
  out_of_range,  // the raw value with every bit set (beyond the DBC range)
  lag,           // first-order lag of `tau_s` (a slow sensor: an aged lambda probe)
  // frames, transmitted and received
  drop,          // not sent; not seen
  delay,         // sent or seen `cycles` cycles late (its payload of then, counter included)
  bad_checksum,  // checksum byte inverted
  frozen_counter,    // the counter repeats the last one before the fault
  skipping_counter,  // the counter steps by 2
  wrong_length,  // `length` bytes (default one short)
  duplicate,     // sent twice; seen twice
};
const char* to_string(FaultTarget target);
const char* to_string(FaultKind kind);

struct Fault {
  FaultTarget target = FaultTarget::signal;
  FaultKind kind = FaultKind::stuck;
  std::string name;  // the DBC signal or frame, or the model input
  double at_s = 0.0, until_s = std::numeric_limits<double>::infinity();
  bool has_value = false;
  double value = 0.0, offset = 0.0, gain = 1.0, sigma = 0.0, rate = 0.0, tau_s = 0.0;
  std::uint64_t seed = 0;
  int cycles = 1, length = -1;
  std::string where;  // "file:line:col" of its entry, for later errors

  std::string describe() const;  // "Lambda stuck at 0.85 from 5 s to 6 s"
};

// What one fault did in a run, for the report.
struct FaultStats {
  std::string description, target, kind, name;
  double at_s = 0.0, until_s = 0.0;
  std::uint64_t applied = 0;                // values changed or frames affected
  double first_s = -1.0, last_s = -1.0;     // simulated time of the first and last, -1: never
};

// The fault's value on a transmitted signal, a received command or an input `v` at
// time `t_s` (`t0_s`: its start); `held` is the last value before the fault
// (stuck without a value), `state` the lag's. Counter-based noise: the draw
// depends on the seed and the step only.
double faulted_value(const Fault& f, double v, double t_s, double t0_s, double h_s, std::int64_t step, double held,
                     double& state);

}  // namespace hilsim::can_bridge
