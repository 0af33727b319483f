// The faults of a run (faults.hpp) applied where the CAN bridge hands them
// its values and frames, at the tick each counts at: the bridge frames and
// sends, the injector decides what the faults make of it. Its hooks, all
// called on the bridge's I/O thread:
//   at_tick            before a tick's frames: faults start and end (a model
//                      input's fault sets the input there);
//   transmitted_value  per value the simulator sends, before the range clamp;
//   counter_step, transmitted_frame
//                      per frame sent: its counter, then its bytes, length
//                      and copies;
//   received_frame     per frame the simulator receives, before its checks:
//                      its bytes, length and how many copies the bridge sees;
//   received_command   per command the simulator receives (and per fail-safe
//                      value it falls back to).
// A received frame's faults act by the step it counts at (the tick it
// answers in lock-step), whatever tick the I/O thread has reached.
// Nothing here allocates once it is made.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hilsim/can_bridge/bindings.hpp"
#include "hilsim/can_bridge/faults.hpp"
#include "hilsim/executive/coupling.hpp"
#include "hilsim/models/error.hpp"

namespace hilsim::can_bridge {

// A fault the bindings cannot carry out (a frame not sent, a command not
// received, an input a command drives): a configuration error naming the
// fault's entry.
class FaultError : public ErrorOf<ErrorKind::configuration> {
 public:
  using ErrorOf::ErrorOf;
};

// What the injector tells its bridge at a tick: fault `index` (in the list's
// order) started (`inserted`) or ended.
class FaultListener {
 public:
  virtual void fault_changed(std::size_t index, bool inserted, std::int64_t k) = 0;

 protected:
  ~FaultListener() = default;
};

class FaultInjector {
 public:
  // Resolves each fault against the bindings (transmit and receive in their
  // order: the indices of the hooks) and the model's external inputs; fills
  // `stats`, one entry per fault, which it keeps counting into. Throws
  // FaultError.
  FaultInjector(const std::vector<Fault>& faults, const Bindings& bindings, executive::CoupledSystem& system,
                double h_s, bool lockstep, std::vector<FaultStats>& stats);

  void at_tick(std::int64_t k, FaultListener& listener);
  bool any_active() const { return any_active_; }

  // Value `dbc` of signal i of transmitted frame f at step k as the active
  // faults make it; `beyond`: out of range, not to be clamped.
  double transmitted_value(std::size_t f, std::size_t i, double dbc, std::int64_t k, bool& beyond);
  // How frame f's counter steps this send: 1, 0 (frozen) or 2 (skipping).
  int counter_step(std::size_t f) const;
  // Frame f's encoded payload as sent: its bytes, length and how many
  // copies go out (0: dropped, or a delay with nothing that old yet).
  void transmitted_frame(std::size_t f, std::int64_t k, std::array<std::uint8_t, 8>& data, std::uint8_t& length,
                         int& copies);
  // Received frame r as it came off the bus at step k: its bytes, length and
  // how many copies the bridge checks (0: dropped, or delayed).
  void received_frame(std::size_t r, std::int64_t k, std::array<std::uint8_t, 8>& data, std::uint8_t& length,
                      int& copies);
  // Command i of received frame r, `dbc` as it arrived (`valid`) or the
  // fail-safe's value; false: the actuator ignores it (stuck where it is).
  bool received_command(std::size_t r, std::size_t i, double& dbc, std::int64_t k, bool valid);

 private:
  struct Payload {
    std::array<std::uint8_t, 8> data;
    std::uint8_t length;
  };
  // Per fault: where it acts and what it keeps while it does.
  struct State {
    const Fault* fault;
    FaultStats* stats;
    std::int64_t from_step, until_step;  // active in [from, until)
    std::size_t frame = 0, signal = 0;   // transmit (signal, frame) or receive (command, frame) index
    bool received = false;               // a frame fault: on a received frame
    std::size_t input = 0;               // an input fault's external input
    bool active = false;
    double held = 0.0, lag = 0.0;        // the value before it; a lag's state
    std::vector<Payload> payloads{};     // delay: the frame's last payloads, a ring
    std::uint64_t frames = 0;            // delay: payloads seen; skipping counter: frames in the fault
    int counter = -1;                    // frozen counter: the last one before the fault (-1: none yet)
  };

  void count(State& s, std::int64_t k);
  // A frame fault that changes the payload's bytes, length or copies, in
  // either direction; `active`: at this frame.
  void break_frame(State& s, bool active, std::int64_t k, std::array<std::uint8_t, 8>& data, std::uint8_t& length,
                   int& copies);

  const Bindings& bindings_;
  executive::CoupledSystem& system_;
  double h_s_;
  std::vector<State> faults_;
  bool any_active_ = false;
  // Each value as last sent and each command as last received, before any
  // fault: what a fault without a value of its own holds.
  std::vector<std::vector<double>> last_sent_, last_received_;
};

}  // namespace hilsim::can_bridge
