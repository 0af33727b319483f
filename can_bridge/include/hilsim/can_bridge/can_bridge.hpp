// The CAN bridge: engine outputs out as DBC frames, ECU commands in as
// sample-and-hold external inputs, on one SocketCAN interface (or any
// CanTransport).
//
// Real-time split (libcosim's observer/manipulator, with the I/O off the
// workers): at every CAN tick (the greatest common divisor of the frames'
// cycle times, in communication steps) worker 0, as an Observer, copies the
// transmitted outputs of step k into a preallocated single-producer ring
// (executive::SpscRing) and signals an eventfd; that is all a worker does.
// The bridge's own I/O thread waits in poll() on the eventfd and the
// socket: it sends each frame whose cycle divides k (so frames are
// phase-locked to simulated time, never to the kernel's broadcast-manager
// timers), and decodes, checks and applies received commands with
// CoupledSystem::set_input. A command frame that is
// silent for its timeout (simulated time) or arrives malformed (wrong
// length, bad checksum, counter jump, value out of range) puts its inputs to
// their fail-safe values until the next valid frame; every such event is
// counted for the run report. A full ring or socket queue drops and counts.
//
// Lock-step (run.mode: lockstep): each tick's frames end with HIL_Tick;
// the I/O thread then reads the bus until every command frame due at the
// tick (its cycle divides the tick) has arrived once, applies them, and
// opens the step after the tick to every worker (executive::StepGate). Only
// then: commands take effect at that step and no other, so a run is a
// function of its inputs. No answer within lockstep_timeout_s (wall) ends
// the run, naming the frame and the tick.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hilsim/can_bridge/bindings.hpp"
#include "hilsim/can_bridge/fault_injector.hpp"
#include "hilsim/can_bridge/faults.hpp"
#include "hilsim/can_bridge/socketcan.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/run_events.hpp"
#include "hilsim/executive/spsc_ring.hpp"
#include "hilsim/executive/timing_stats.hpp"

namespace hilsim::can_bridge {

// What a signal carries, for the report (and tools that compare frames
// with outputs.csv): DBC value = model value * scale + offset.
struct SignalBinding {
  std::string signal, port, unit;
  double scale = 1.0, offset = 0.0;
  double failsafe = 0.0;  // received signals, DBC unit; NaN: holds the last value
};

struct TxFrameStats {
  std::string name;
  std::vector<SignalBinding> signals;
  std::uint32_t id = 0;
  std::uint32_t cycle_ms = 0;
  std::uint64_t sent = 0, queue_full = 0, failed = 0;
  std::uint64_t clamped = 0;  // frames with a value clamped into the DBC range
  executive::DurationStats interval;  // between sends, wall clock
  executive::DurationStats latency;   // step published -> frame sent
};

enum class RxFault { none, timeout, wrong_length, bad_checksum, counter_jump, out_of_range };
const char* to_string(RxFault fault);

struct RxFrameStats {
  std::string name;
  std::vector<SignalBinding> signals;
  std::uint32_t id = 0;
  std::uint32_t cycle_ms = 0;
  double timeout_s = 0.0;
  std::uint64_t accepted = 0, timeouts = 0, wrong_length = 0, bad_checksum = 0, counter_jumps = 0,
                out_of_range = 0;
  std::uint64_t failsafe_entries = 0;
  double first_failsafe_s = -1.0;   // simulated time, -1: never
  RxFault first_fault = RxFault::none;
  bool in_failsafe_at_end = false;
  executive::DurationStats interval;  // between arrivals, kernel timestamps
};

struct BusStats {
  std::uint64_t error_frames = 0, bus_off = 0;
  std::uint64_t unexpected_frames = 0;  // IDs, RTR or extended frames nobody bound
  std::uint64_t kernel_drops = 0;       // SO_RXQ_OVFL
  std::uint64_t receive_errors = 0;
  std::uint64_t ticks_dropped = 0;      // ring full: the I/O thread fell behind
};

struct CanStats {
  std::string interface_name, bindings_file;
  std::vector<TxFrameStats> transmit;
  std::vector<RxFrameStats> receive;
  std::vector<FaultStats> faults;  // the inserted faults, in their list's order
  BusStats bus;
  executive::RtObtained io_thread;
};

// What the bridge reports as run events (executive::RunEvent, kinds in
// this order in its catalog): a command frame's fault (each one, whether
// or not it entered the fail-safe; subject: the frame, detail: the fault),
// a valid frame ending a fail-safe, a bus error frame, once per cycle of
// the slowest transmitted frame the totals, and an inserted fault starting
// and ending (subject: the command frames, then the faults in their list's
// order). Every event carries the running totals (kEventValues). Beside the
// events, every frame it sends and every command frame it receives goes to
// the sink (EventSink::on_frame), at the step it is sent at or counts at.
enum class CanEventKind : std::uint16_t { fault, failsafe_left, bus_error, status, fault_inserted, fault_removed };
const char* to_string(CanEventKind kind);
inline constexpr const char* kEventValues[] = {"frames_sent", "frames_accepted", "command_faults", "error_frames",
                                               "frames_dropped"};  // dropped: queue full, ticks, kernel

struct CanBridgeSettings {
  std::size_t queue_ticks = 256;   // ring capacity, in CAN ticks
  executive::RtRequest io_thread{-1, 0, false};  // core -1 in lock-step: the CPU it starts on
  bool lockstep = false;
  double lockstep_timeout_s = 1.0;  // wall clock, per tick
  std::vector<Fault> faults;        // inserted at their simulated times (faults.hpp)
  // What the bridge times its frames with (the executive's, where the run has one; not owned).
  executive::Clock* clock = &executive::monotonic_clock();
};

// The frame that ends each tick (configs/engine.dbc), what a lock-step
// controller answers.
inline constexpr const char* kTickFrame = "HIL_Tick";

class CanBridge final : public executive::Observer, public executive::StepGate, private FaultListener {
 public:
  // Over `transport` (a CanSocket, or a MemoryBus endpoint in tests).
  // Throws CanError if the eventfd cannot be made, config::ConfigError for
  // lock-step bindings that do not send HIL_Tick, FaultError for a fault on a
  // frame or signal the bindings do not carry.
  CanBridge(std::unique_ptr<CanTransport> transport, Bindings bindings, executive::CoupledSystem& system,
            CanBridgeSettings settings);
  ~CanBridge() override;
  CanBridge(const CanBridge&) = delete;
  CanBridge& operator=(const CanBridge&) = delete;

  // How the bridge's events read (kinds, command frames, faults, totals),
  // for a sink to know before the run.
  executive::EventCatalog event_catalog() const;

  // Starts the I/O thread; `exec` feeds the status frame's overrun count.
  // `events`, if given, sees every event as producer `producer` (not owned).
  void start(const executive::Executive& exec, executive::EventSink* events = nullptr, std::size_t producer = 0);
  // Sends what is still queued, stops and joins the I/O thread.
  void stop();

  void on_step_end(std::int64_t k, const executive::CoupledSystem& system) override;

  std::int64_t tick_steps() const { return tick_steps_; }

  // The lock-step gate: every step after a tick waits for its answer.
  bool gates(std::int64_t k) const override { return settings_.lockstep && k > 0 && (k - 1) % tick_steps_ == 0; }
  bool wait_open(std::int64_t k, const std::atomic<bool>& abort) override;
  std::string failure() const override;
  // Complete after stop().
  const CanStats& stats() const { return stats_; }

 private:
  // Per transmitted frame: its binding, its report entry, and what the I/O
  // thread keeps from send to send.
  struct TxState {
    const TxFrame* frame;
    std::size_t binding;  // its index in the bindings' transmit list (the fault injector's)
    TxFrameStats* stats;
    std::size_t port_values;  // its values in a ring slot (after the previous frame's)
    std::uint8_t counter = 0;
    std::int64_t last_send_ns = 0;
  };
  // Per received (command) frame, likewise.
  struct RxState {
    const RxFrame* frame;
    RxFrameStats* stats;
    std::int64_t last_valid_step = 0;
    std::uint8_t last_counter = 0;
    bool resync = true;       // accept any counter next (start, after a fault)
    bool failsafe = false;
    std::int64_t last_arrival_ns = 0;
    std::int64_t period_steps = 1;  // its cycle
    bool arrived = false;           // lock-step: since its tick went out
  };
  void io_loop();
  void drain_ticks();
  // Reads what the socket holds; `k`: the step its frames count at.
  void drain_socket(std::int64_t k);
  // Lock-step: reads until each command frame due at tick k has arrived.
  bool await_answer(std::int64_t k);
  void open_gate(std::int64_t first_step);
  void send_frames(std::int64_t k, std::int64_t published_ns, const double* values);
  void check_timeouts(std::int64_t k);
  void handle(const ReceivedFrame& f, std::int64_t k);
  // Received frame r's bytes as the faults left them: checked, and applied if valid.
  void check(std::size_t r, const std::array<std::uint8_t, 8>& data, std::uint8_t length, std::int64_t k);
  void enter_failsafe(std::size_t r, RxFault why, std::int64_t k);
  void fault_changed(std::size_t index, bool inserted, std::int64_t k) override;
  void emit(CanEventKind kind, std::int64_t k, std::int32_t r = -1, RxFault fault = RxFault::none);
  // A frame sent (as it went out) or received (as it came in, before the faults), for the run's log.
  void record(const can_frame& f, std::int64_t k, bool transmitted);

  std::unique_ptr<CanTransport> transport_;
  Bindings bindings_;
  executive::CoupledSystem& system_;
  CanBridgeSettings settings_;
  const executive::Executive* exec_ = nullptr;
  executive::EventSink* events_ = nullptr;
  std::size_t producer_ = 0;
  std::int64_t status_steps_ = 1;  // the slowest transmitted frame's cycle
  int event_fd_ = -1;
  std::int64_t tick_steps_ = 1;
  double h_s_;

  // The ring: per slot the step, when it was published (ns after epoch_ns_,
  // so exact in a double), then each transmitted frame's port values in turn.
  static constexpr std::size_t kTickHeader = 2;
  executive::Clock& clock_;  // settings_.clock: its reads are thread-safe
  const std::int64_t epoch_ns_;
  executive::SpscRing ring_;
  std::atomic<std::uint64_t> ticks_dropped_{0};

  // One entry per frame, in the bindings' order; their stats point into
  // stats_, whose frame lists are sized once, in the constructor.
  std::vector<TxState> tx_;
  std::vector<RxState> rx_;
  std::optional<FaultInjector> faults_;  // made once the frames are: it reads them
  std::vector<double> decoded_;         // scratch, kMaxSignals
  std::vector<double> tx_values_;       // scratch, kMaxSignals
  std::atomic<bool> stopping_{false};
  std::thread io_;
  CanStats stats_;

  // Lock-step: the first step the workers may start (kNoGate once the gate
  // failed or the run is over), and whether and why it failed.
  static constexpr std::int64_t kNoGate = INT64_MAX;
  std::atomic<std::int64_t> released_{0};
  std::atomic<bool> gate_failed_{false};
  std::string failure_;  // written before gate_failed_ is set
};

}  // namespace hilsim::can_bridge
