// The bridge over each transport: the in-memory bus everywhere (so its
// timeouts, malformed frames, fail-safes and recovery are checked on every
// host), and a real interface (vcan0 in the guest harness, tests/guest/; on a
// host without SocketCAN those skip). The engine runs as fast as possible
// with the bridge as an observer, and a peer on the same bus plays the ECU.
#include "hilsim/can_bridge/can_bridge.hpp"
#include "hilsim/can_bridge/fault_list.hpp"
#include "hilsim/can_bridge/memory_bus.hpp"

#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <poll.h>
#include <sys/socket.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <sstream>
#include <thread>
#include <tuple>

#include <yaml-cpp/yaml.h>

#include "hilsim/config/run_config.hpp"
#include "engine_can_config.hpp"
#include "source_tree.hpp"
#include "vcan.hpp"

namespace hilsim::can_bridge {
namespace {

// Every output of every step, for comparing with what went out.
class OutputLog final : public executive::Observer {
 public:
  void on_step_end(std::int64_t, const executive::CoupledSystem& system) override {
    std::vector<std::vector<double>> step;
    for (std::size_t i = 0; i < system.num_partitions(); ++i) {
      auto y = system.outputs(i, system.published_step());
      step.emplace_back(y.begin(), y.end());
    }
    steps.push_back(std::move(step));
  }
  std::vector<std::vector<std::vector<double>>> steps;
};

// The throttle command each step ran with (read on worker 0 after the step,
// before the bridge hands that step's tick to its I/O thread).
class InputLog final : public executive::Observer {
 public:
  void on_step_end(std::int64_t, const executive::CoupledSystem& system) override {
    for (std::size_t e = 0; e < system.externals().size(); ++e) {
      const std::string& name = system.externals()[e].name;
      if (name == "airpath.throttle_cmd") throttle.push_back(system.input_value(e));
      if (name == "cyl2.misfire") misfire.push_back(system.input_value(e));
      if (name == "airpath.boost_leak_area") leak.push_back(system.input_value(e));
    }
  }
  std::vector<double> throttle, misfire, leak;
};

// Every event and frame the bridge reports (on its I/O thread; read after stop()).
class EventLog final : public executive::EventSink {
 public:
  void on_event(std::size_t producer, const executive::RunEvent& e) override {
    EXPECT_EQ(producer, 3u);  // as given to start()
    events.push_back(e);
  }
  void on_frame(std::size_t producer, const executive::BusFrame& f) override {
    EXPECT_EQ(producer, 3u);
    frames.push_back(f);
  }
  std::vector<executive::BusFrame> frames;
  std::vector<executive::RunEvent> of(CanEventKind kind) const {
    std::vector<executive::RunEvent> out;
    for (const auto& e : events)
      if (e.kind == static_cast<std::uint16_t>(kind)) out.push_back(e);
    return out;
  }
  std::vector<executive::RunEvent> events;
};
// The running totals an event carries, by name (kEventValues).
double total(const executive::RunEvent& e, const char* name) {
  for (std::size_t i = 0; i < std::size(kEventValues); ++i)
    if (std::string(kEventValues[i]) == name) return e.values[i];
  ADD_FAILURE() << "no total " << name;
  return NAN;
}

// A command frame as an ECU would send it, with its counter and checksum; a
// length or a flipped bit makes it malformed.
can_frame command_frame(const char* frame, std::vector<double> values, std::uint8_t counter, int length = 8,
                        int flip_bit = -1) {
  const MessageCodec& m = *compiled_dbc().find(frame);
  std::array<std::uint8_t, 8> data{};
  encode_frame(m, values.data(), counter, data);
  if (flip_bit >= 0) data[flip_bit / 8] ^= static_cast<std::uint8_t>(1u << (flip_bit % 8));
  can_frame f{};
  f.can_id = m.id;
  f.len = static_cast<std::uint8_t>(length);
  std::memcpy(f.data, data.data(), 8);
  return f;
}

enum class Transport { memory, socketcan };
std::string transport_name(Transport t) { return t == Transport::memory ? "Memory" : "SocketCAN"; }

class BridgeFixture : public ::testing::Test {
 protected:
  void open(Transport transport, CanBridgeSettings settings = {}) {
    if (transport == Transport::socketcan && !testing::kernel_has_socketcan())
      GTEST_SKIP() << "no SocketCAN in this kernel: tests/guest runs this in the guest harness";
    cfg_ = testing::engine_can_core_config();
    system_ = std::make_unique<executive::CoupledSystem>(cfg_.assembly, cfg_.partitions, cfg_.coupling,
                                                         cfg_.communication_step_s, cfg_.inputs);
    Bindings b = load_bindings(testing::source_path("configs/can/engine_bindings.yaml"), compiled_dbc(), *system_);
    bindings_ = b;
    std::unique_ptr<CanTransport> mine;
    if (transport == Transport::memory) {
      mine = bus_.open(b.receive_ids());
      peer_ = bus_.open();
    } else {
      mine = std::make_unique<CanSocket>(CanSocket::open(testing::test_can_interface(), b.receive_ids()));
      peer_ = std::make_unique<CanSocket>(CanSocket::open(testing::test_can_interface()));
      const int big = 4 << 20;
      ::setsockopt(peer_->fd(), SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);
    }
    bridge_ = std::make_unique<CanBridge>(std::move(mine), std::move(b), *system_, settings);
  }

  executive::RunResult run(double seconds, executive::Mode mode = executive::Mode::afap) {
    executive::ExecutiveSettings s;
    s.mode = mode;
    s.steps = std::llround(seconds / cfg_.communication_step_s);
    if (mode == executive::Mode::lockstep) s.gate = bridge_.get();
    executive::Executive exec(*system_, s, {&log_, &inputs_, bridge_.get()});
    bridge_->start(exec, &events_, 3);
    std::atomic<bool> stop{false};
    executive::RunResult r = exec.run(stop);
    bridge_->stop();
    return r;
  }

  void send(const char* frame, std::vector<double> values, std::uint8_t counter, int length = 8,
            int flip_bit = -1) {
    ASSERT_EQ(peer_->send(command_frame(frame, values, counter, length, flip_bit)), SendResult::sent);
  }
  void send_all_valid(std::uint8_t counter) {
    send("ECU_Airpath", airpath_, counter);
    send("ECU_Ignition", ignition_, counter);
    send("ECU_Fuel", fuel_, counter);
  }

  double input(const std::string& name) const {
    for (std::size_t e = 0; e < system_->externals().size(); ++e)
      if (system_->externals()[e].name == name) return system_->input_value(e);
    ADD_FAILURE() << "no input " << name;
    return NAN;
  }
  const RxFrameStats& rx(const char* name) const {
    for (const auto& r : bridge_->stats().receive)
      if (r.name == name) return r;
    throw std::runtime_error(name);
  }
  void expect_failsafe_inputs() const {
    EXPECT_DOUBLE_EQ(input("crankshaft.speed_setpoint"), 2500.0);  // held
    EXPECT_DOUBLE_EQ(input("airpath.throttle_cmd"), 0.0);
    EXPECT_DOUBLE_EQ(input("airpath.wastegate_cmd"), 1.0);
    EXPECT_DOUBLE_EQ(input("cyl2.spark_adv"), 0.0);
    EXPECT_DOUBLE_EQ(input("cyl3.fuel_mass"), 0.0);
  }

  config::RunConfig cfg_;
  std::unique_ptr<executive::CoupledSystem> system_;
  Bindings bindings_;
  MemoryBus bus_;  // before its endpoints: it outlives them
  std::unique_ptr<CanBridge> bridge_;
  std::unique_ptr<CanTransport> peer_;
  OutputLog log_;
  InputLog inputs_;
  EventLog events_;
  std::vector<double> airpath_{30.0, 50.0, 10.0, 5.0}, ignition_{20.0, 21.0, 22.0, 23.0},
      fuel_{10.0, 11.0, 12.5, 13.0};
};

class BridgeRun : public BridgeFixture, public ::testing::WithParamInterface<Transport> {
 protected:
  void SetUp() override { open(GetParam()); }
};

TEST_P(BridgeRun, EachFrameCarriesTheOutputsOfItsStepOnItsCycle) {
  const executive::RunResult r = run(0.2);
  ASSERT_EQ(r.steps_done, 4000);
  std::map<std::uint32_t, std::vector<can_frame>> got;
  for (ReceivedFrame f{}; peer_->receive(f);) got[f.frame.can_id].push_back(f.frame);
  for (std::size_t t = 0; t < bindings_.transmit.size(); ++t) {
    const TxFrame& tx = bindings_.transmit[t];
    const MessageCodec& m = *tx.message;
    const auto& frames = got[m.id];
    // Steps 0 .. 3999: one frame at every multiple of the cycle.
    EXPECT_EQ(frames.size(), static_cast<std::size_t>((4000 + tx.period_steps - 1) / tx.period_steps)) << m.name;
    EXPECT_EQ(bridge_->stats().transmit[t].sent, frames.size()) << m.name;
    for (std::size_t j = 0; j < frames.size(); ++j) {
      std::vector<double> v(m.signals.size());
      const DecodedFrame d = decode_frame(m, frames[j].data, frames[j].len, v.data());
      ASSERT_EQ(d.check, FrameCheck::ok) << m.name;
      EXPECT_EQ(d.counter, j & 0x0F) << m.name;
      const auto k = static_cast<std::size_t>(j) * static_cast<std::size_t>(tx.period_steps);
      for (std::size_t i = 0; i < m.signals.size(); ++i) {
        const TxSource& s = tx.signals[i];
        double want = 0.0;
        switch (s.kind) {
          case TxSource::port: want = s.to_dbc(log_.steps[k][s.partition][s.output]); break;
          case TxSource::sim_time: want = static_cast<double>(k) * cfg_.communication_step_s; break;
          case TxSource::overruns: want = 0.0; break;  // as fast as possible: no deadlines
          case TxSource::failsafe_active: want = k >= 1200 ? 1.0 : 0.0; break;  // silent ECU, 50 ms timeout
          case TxSource::fault_active: want = 0.0; break;  // none inserted
        }
        want = std::clamp(want, m.signals[i].minimum, m.signals[i].maximum);
        EXPECT_NEAR(v[i], want, m.signals[i].scale / 2 * (1 + 1e-6)) << m.name << "." << m.signals[i].name << " frame " << j;
      }
    }
  }
}

TEST_P(BridgeRun, ValidCommandsBecomeTheInputs) {
  send_all_valid(0);
  send_all_valid(1);
  send("BENCH_Dyno", {3000.0, 55.5}, 0);
  run(0.02);  // shorter than the 50 ms timeout
  EXPECT_EQ(rx("ECU_Airpath").accepted, 2u);
  EXPECT_EQ(rx("ECU_Fuel").failsafe_entries, 0u);
  EXPECT_DOUBLE_EQ(input("airpath.throttle_cmd"), 30.0);
  EXPECT_DOUBLE_EQ(input("airpath.wastegate_cmd"), 0.5);
  EXPECT_DOUBLE_EQ(input("airpath.cam_ex_cmd"), 5.0);
  EXPECT_DOUBLE_EQ(input("cyl4.spark_adv"), 23.0);
  EXPECT_NEAR(input("cyl3.fuel_mass"), 12.5e-6, 1e-15);
  EXPECT_DOUBLE_EQ(input("crankshaft.speed_setpoint"), 3000.0);
  EXPECT_DOUBLE_EQ(input("crankshaft.load_torque"), 55.5);
}

TEST_P(BridgeRun, SilentCommandsDriveTheFailSafesAfterTheirTimeout) {
  const executive::RunResult r = run(0.1);
  EXPECT_EQ(r.end, executive::RunResult::End::completed);
  for (const char* name : {"ECU_Airpath", "ECU_Ignition", "ECU_Fuel", "BENCH_Dyno"}) {
    const RxFrameStats& s = rx(name);
    EXPECT_EQ(s.timeouts, 1u) << name;
    EXPECT_EQ(s.failsafe_entries, 1u) << name;
    EXPECT_EQ(s.first_fault, RxFault::timeout) << name;
    // Checked at each 10 ms tick: after the 50 ms timeout, within one tick.
    EXPECT_GT(s.first_failsafe_s, 0.05) << name;
    EXPECT_LE(s.first_failsafe_s, 0.06 + 1e-9) << name;
    EXPECT_TRUE(s.in_failsafe_at_end) << name;
  }
  expect_failsafe_inputs();
  // One timeout event per command frame, at the step that saw it; one
  // status event per 100 ms (ENG_Status's cycle): the one at t = 0.
  const auto faults = events_.of(CanEventKind::fault);
  ASSERT_EQ(faults.size(), bridge_->stats().receive.size());
  const executive::EventCatalog catalog = bridge_->event_catalog();
  for (const executive::RunEvent& e : faults) {
    EXPECT_EQ(catalog.details.at(static_cast<std::size_t>(e.detail)), "timeout");
    EXPECT_EQ(catalog.subjects.at(static_cast<std::size_t>(e.subject)),
              bridge_->stats().receive[static_cast<std::size_t>(e.subject)].name);
    EXPECT_NEAR(static_cast<double>(e.step) * cfg_.communication_step_s,
                bridge_->stats().receive[static_cast<std::size_t>(e.subject)].first_failsafe_s, 1e-12);
  }
  const auto status = events_.of(CanEventKind::status);
  ASSERT_EQ(status.size(), 1u);
  EXPECT_EQ(status[0].step, 0);
  EXPECT_EQ(events_.events.size(), faults.size() + status.size());
}

TEST_P(BridgeRun, AValidFrameAfterAFaultLeavesTheFailSafe) {
  send_all_valid(0);
  send("ECU_Airpath", airpath_, 1, 8, 3);  // corrupted in transit
  airpath_[0] = 40.0;
  send("ECU_Airpath", airpath_, 9, 8);      // any counter after a fault
  run(0.02);
  const RxFrameStats& s = rx("ECU_Airpath");
  EXPECT_EQ(s.bad_checksum, 1u);
  EXPECT_EQ(s.failsafe_entries, 1u);
  EXPECT_FALSE(s.in_failsafe_at_end);
  EXPECT_EQ(s.accepted, 2u);
  EXPECT_DOUBLE_EQ(input("airpath.throttle_cmd"), 40.0);
  const auto faults = events_.of(CanEventKind::fault);
  const auto left = events_.of(CanEventKind::failsafe_left);
  ASSERT_EQ(faults.size(), 1u);
  const executive::EventCatalog catalog = bridge_->event_catalog();
  EXPECT_EQ(catalog.details.at(static_cast<std::size_t>(faults[0].detail)), "bad checksum");
  EXPECT_EQ(catalog.subjects.at(static_cast<std::size_t>(faults[0].subject)), "ECU_Airpath");
  EXPECT_EQ(catalog.subject_ids.at(static_cast<std::size_t>(faults[0].subject)), 0x200);
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].subject, faults[0].subject);
  EXPECT_EQ(left[0].detail, -1);
  EXPECT_EQ(total(left[0], "command_faults"), 1.0);
}

TEST_P(BridgeRun, BusErrorFramesAreCounted) {
  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  e.len = CAN_ERR_DLC;
  if (peer_->send(e) != SendResult::sent) GTEST_SKIP() << "this kernel does not let a raw socket send error frames";
  run(0.01);
  EXPECT_EQ(bridge_->stats().bus.error_frames, 1u);
  EXPECT_EQ(bridge_->stats().bus.bus_off, 1u);
  const auto bus = events_.of(CanEventKind::bus_error);
  ASSERT_EQ(bus.size(), 1u);
  EXPECT_EQ(total(bus[0], "error_frames"), 1.0);
  EXPECT_EQ(bus[0].subject, -1);
}

// Each malformed frame: counted under its own fault, the frame's inputs go
// to their fail-safes, and the run goes on to its end.
class MalformedFrame : public BridgeFixture, public ::testing::WithParamInterface<std::tuple<Transport, int>> {
 protected:
  void SetUp() override { open(std::get<0>(GetParam())); }
};

TEST_P(MalformedFrame, IsCountedAndDrivesTheFailSafe) {
  send_all_valid(0);
  std::uint64_t RxFrameStats::*counter = nullptr;
  switch (std::get<1>(GetParam())) {
    case 0: send("ECU_Airpath", airpath_, 1, 6), counter = &RxFrameStats::wrong_length; break;
    case 1: send("ECU_Airpath", airpath_, 1, 8, 20), counter = &RxFrameStats::bad_checksum; break;
    case 2: send("ECU_Airpath", airpath_, 3, 8), counter = &RxFrameStats::counter_jumps; break;
    case 3: airpath_[1] = 150.0, send("ECU_Airpath", airpath_, 1, 8), counter = &RxFrameStats::out_of_range; break;
  }
  send("ECU_Ignition", {0.0, 0.0, 0.0, 0.0}, 2, 8, 0);  // and a corrupted one of another frame
  send("ECU_Fuel", fuel_, 7, 8);                        // and a counter jump of the third
  const executive::RunResult r = run(0.02);
  EXPECT_EQ(r.end, executive::RunResult::End::completed);
  EXPECT_EQ(r.steps_done, 400);
  const RxFrameStats& s = rx("ECU_Airpath");
  EXPECT_EQ(s.*counter, 1u);
  EXPECT_EQ(s.accepted, 1u);
  EXPECT_EQ(s.failsafe_entries, 1u);
  EXPECT_TRUE(s.in_failsafe_at_end);
  EXPECT_EQ(rx("ECU_Ignition").bad_checksum, 1u);
  EXPECT_EQ(rx("ECU_Fuel").counter_jumps, 1u);
  expect_failsafe_inputs();
}

// An I/O thread that falls behind (here: one not started until the run is
// over) finds the ring full: the worker drops those ticks and counts them,
// never waits; the queued ones still go out, their latency measured from
// when the worker published them.
// The bridge times its frames on the clock it is given (the run's: the TSC where it is usable), not
// on one of its own: a clock that stands still gives every latency and interval as 0.
TEST_F(BridgeFixture, FramesAreTimedOnTheClockTheBridgeIsGiven) {
  struct StillClock final : executive::Clock {
    std::int64_t now_ns() override { return 1'000'000'000; }
    void sleep_until_ns(std::int64_t) override {}
    void poll_until_ns(std::int64_t) override {}
  } still;
  open(Transport::memory);
  CanBridgeSettings settings;
  settings.clock = &still;
  bridge_ = std::make_unique<CanBridge>(bus_.open(bindings_.receive_ids()), bindings_, *system_, settings);
  executive::ExecutiveSettings s;
  s.mode = executive::Mode::afap;
  s.steps = 3 * bridge_->tick_steps();
  executive::Executive exec(*system_, s, {bridge_.get()});
  std::atomic<bool> stop{false};
  bridge_->start(exec);
  ASSERT_EQ(exec.run(stop).steps_done, s.steps);
  bridge_->stop();
  const TxFrameStats& tick = bridge_->stats().transmit.back();
  ASSERT_GE(tick.sent, 2u) << tick.name;
  EXPECT_EQ(tick.latency.max_ns(), 0) << tick.name;
  EXPECT_EQ(tick.interval.max_ns(), 0) << tick.name;
}

TEST_F(BridgeFixture, AFullRingDropsTicksAndCountsThem) {
  open(Transport::memory);
  CanBridgeSettings settings;
  settings.queue_ticks = 3;
  bridge_ = std::make_unique<CanBridge>(bus_.open(bindings_.receive_ids()), bindings_, *system_, settings);
  const std::int64_t tick = bridge_->tick_steps();
  executive::ExecutiveSettings s;
  s.mode = executive::Mode::afap;
  s.steps = 20 * tick;
  executive::Executive exec(*system_, s, {bridge_.get()});
  std::atomic<bool> stop{false};
  ASSERT_EQ(exec.run(stop).steps_done, s.steps);
  bridge_->start(exec);
  bridge_->stop();
  EXPECT_EQ(bridge_->stats().bus.ticks_dropped, 17u);
  for (std::size_t t = 0; t < bindings_.transmit.size(); ++t) {
    const TxFrameStats& st = bridge_->stats().transmit[t];
    std::uint64_t due = 0;  // of the three queued ticks
    for (std::int64_t k = 0; k < 3 * tick; k += tick) due += k % bindings_.transmit[t].period_steps == 0;
    EXPECT_EQ(st.sent, due) << st.name;
    EXPECT_EQ(st.latency.count(), st.sent) << st.name;
    EXPECT_GE(st.latency.min_ns(), 0) << st.name;
    EXPECT_LT(st.latency.max_ns(), 60'000'000'000) << st.name;
  }
}

// A controller that speaks only CAN, as a lock-step controller must: it
// answers each HIL_Tick with all four command frames, its throttle command
// a function of the tick's number (1, 2, ...), for `answered` ticks.
class TickController {
 public:
  static double throttle(int tick) { return 10.0 + tick % 7; }

  TickController(CanTransport& bus, int answered) : bus_(bus), answered_(answered), thread_([this] { loop(); }) {}
  ~TickController() {
    stop_ = true;
    thread_.join();
  }

 private:
  void loop() {
    const MessageCodec& tick = *compiled_dbc().find("HIL_Tick");
    int ticks = 0;
    while (!stop_) {
      pollfd p{bus_.fd(), POLLIN, 0};
      ::poll(&p, 1, 20);
      for (ReceivedFrame f{}; bus_.receive(f);) {
        if ((f.frame.can_id & CAN_EFF_MASK) != tick.id || ++ticks > answered_) continue;
        const auto counter = static_cast<std::uint8_t>(ticks & 0x0F);
        bus_.send(command_frame("ECU_Airpath", {throttle(ticks), 50.0, 10.0, 5.0}, counter));
        bus_.send(command_frame("ECU_Ignition", {20.0, 21.0, 22.0, 23.0}, counter));
        bus_.send(command_frame("ECU_Fuel", {10.0, 11.0, 12.5, 13.0}, counter));
        bus_.send(command_frame("BENCH_Dyno", {2500.0, 0.0}, counter));
      }
    }
  }

  CanTransport& bus_;
  const int answered_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

CanBridgeSettings lockstep(double timeout_s) {
  CanBridgeSettings s;
  s.lockstep = true;
  s.lockstep_timeout_s = timeout_s;
  return s;
}

TEST_P(BridgeRun, InLockStepATicksCommandsApplyFromTheStepAfterItAndAtNoOtherStep) {
  open(GetParam(), lockstep(10.0));
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 1000);
    return run(0.2, executive::Mode::lockstep);
  }();
  ASSERT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
  const std::int64_t tick = bridge_->tick_steps();
  ASSERT_EQ(inputs_.throttle.size(), 4000u);
  EXPECT_EQ(inputs_.throttle[0], 12.0);  // the config's, until the first answer
  for (std::size_t k = 1; k < inputs_.throttle.size(); ++k) {
    const int answered = static_cast<int>((static_cast<std::int64_t>(k) - 1) / tick) + 1;  // ticks 0, tick, 2 tick ...
    ASSERT_EQ(inputs_.throttle[k], TickController::throttle(answered)) << "step " << k;
  }
  EXPECT_EQ(rx("ECU_Airpath").accepted, 4000u / static_cast<std::size_t>(tick));
  EXPECT_EQ(rx("ECU_Airpath").timeouts, 0u);
}

TEST_P(BridgeRun, TwoLockStepRunsGiveTheSameOutputsBitForBit) {
  std::vector<std::vector<std::vector<double>>> first;
  for (int run_no = 0; run_no < 2; ++run_no) {
    peer_.reset();
    bridge_.reset();
    log_ = {};
    open(GetParam(), lockstep(10.0));
    TickController ecu(*peer_, 1000);
    ASSERT_EQ(run(0.1, executive::Mode::lockstep).end, executive::RunResult::End::completed);
    if (run_no == 0) first = log_.steps;
  }
  ASSERT_EQ(log_.steps.size(), 2000u);
  EXPECT_TRUE(log_.steps == first);
}

TEST_P(BridgeRun, InLockStepAnUnpinnedIoThreadIsPinnedToAUsableCpu) {
  open(GetParam(), lockstep(10.0));
  {
    TickController ecu(*peer_, 1000);
    ASSERT_EQ(run(0.02, executive::Mode::lockstep).end, executive::RunResult::End::completed);
  }
  const std::vector<int> usable = executive::usable_cpus();
  EXPECT_NE(std::find(usable.begin(), usable.end(), bridge_->stats().io_thread.core), usable.end())
      << "I/O thread on CPU " << bridge_->stats().io_thread.core;
}

TEST_P(BridgeRun, ASilentControllerEndsALockStepRunNamingTheFrameAndTheTick) {
  open(GetParam(), lockstep(0.2));
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 3);  // ticks at 0, 10 and 20 ms; not the one at 30 ms
    return run(0.2, executive::Mode::lockstep);
  }();
  EXPECT_EQ(r.end, executive::RunResult::End::gate_failed);
  EXPECT_NE(r.end_reason.find("no ECU_Airpath (0x200) within 0.2 s of the tick at t = 0.030 s (step 600)"),
            std::string::npos) << r.end_reason;
  EXPECT_LE(r.steps_done, 601);
}

// Fault insertion (faults.hpp): what the ECU reads, the frames it gets and
// what its commands do, from each fault's start to its end.
// The engine's external inputs, which an `input:` fault may name.
const std::vector<std::string>& engine_inputs() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const models::ExternalInput& e :
         testing::engine_can_core_config().assembly.externals)
      v.push_back(e.name);
    return v;
  }();
  return names;
}

CanBridgeSettings with_faults(const char* yaml, CanBridgeSettings s = {}) {
  s.faults = read_faults(YAML::Load(yaml), "faults.yaml", "faults", compiled_dbc(), engine_inputs());
  return s;
}

std::map<std::uint32_t, std::vector<can_frame>> received(CanTransport& peer) {
  std::map<std::uint32_t, std::vector<can_frame>> got;
  for (ReceivedFrame f{}; peer.receive(f);) got[f.frame.can_id].push_back(f.frame);
  return got;
}

struct Decoded {
  FrameCheck check;
  std::uint8_t counter;
  std::vector<double> values;
};
Decoded decode(const char* name, const can_frame& f) {
  const MessageCodec& m = *compiled_dbc().find(name);
  Decoded d{FrameCheck::ok, 0, std::vector<double>(m.signals.size())};
  const DecodedFrame r = decode_frame(m, f.data, f.len, d.values.data());
  d.check = r.check;
  d.counter = r.counter;
  return d;
}

const FaultStats& fault_stats(const CanBridge& b, std::size_t i) { return b.stats().faults.at(i); }

TEST_P(BridgeRun, SignalFaultsChangeWhatTheEcuReadsFromTheirStartToTheirEnd) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.05, until_s: 0.1, signal: MAP, kind: stuck, value: 123.45},
      {at_s: 0.05, signal: Lambda, kind: out_of_range},
      {at_s: 0.1, signal: EngineSpeed, kind: offset, offset: 100},
      {at_s: 0.02, until_s: 0.06, signal: TurboSpeed, kind: stuck}])"));
  ASSERT_EQ(run(0.2).steps_done, 4000);
  auto got = received(*peer_);
  const TxFrame& speed = bindings_.transmit[0];
  ASSERT_EQ(speed.message->name, "ENG_Speed");
  auto dbc_of = [&](const char* frame, std::size_t signal, std::size_t j) {
    for (const TxFrame& tx : bindings_.transmit)
      if (tx.message->name == frame) {
        const TxSource& src = tx.signals[signal];
        return src.to_dbc(log_.steps[j * static_cast<std::size_t>(tx.period_steps)][src.partition][src.output]);
      }
    return std::nan("");
  };
  const auto& intake = got[compiled_dbc().find("ENG_Intake")->id];
  const auto& lambda = got[compiled_dbc().find("ENG_Lambda")->id];
  const auto& engine = got[compiled_dbc().find("ENG_Speed")->id];
  ASSERT_EQ(intake.size(), 20u);
  for (std::size_t j = 0; j < 20; ++j) {
    const double map = decode("ENG_Intake", intake[j]).values[0];
    EXPECT_NEAR(map, j >= 5 && j < 10 ? 123.45 : dbc_of("ENG_Intake", 0, j), 0.005 + 1e-9) << "frame " << j;
    const Decoded l = decode("ENG_Lambda", lambda[j]);
    EXPECT_EQ(l.check, j >= 5 ? FrameCheck::out_of_range : FrameCheck::ok) << "frame " << j;
    if (j >= 5) {
      EXPECT_NEAR(l.values[0], 6.5535, 1e-9);  // every bit of the raw value set
    }
    const double turbo = decode("ENG_Lambda", lambda[j]).values[2];
    EXPECT_EQ(turbo, j >= 2 && j < 6 ? decode("ENG_Lambda", lambda[1]).values[2] : std::round(dbc_of("ENG_Lambda", 2, j) / 5) * 5)
        << "frame " << j;
    EXPECT_NEAR(decode("ENG_Speed", engine[j]).values[0], dbc_of("ENG_Speed", 0, j) + (j >= 10 ? 100.0 : 0.0), 0.125 + 1e-9);
  }
  // ENG_Status says when the bench lies: none active at 0, some at 100 ms.
  const auto& status = got[compiled_dbc().find("ENG_Status")->id];
  ASSERT_EQ(status.size(), 2u);
  EXPECT_EQ(decode("ENG_Status", status[0]).values[3], 0.0);
  EXPECT_EQ(decode("ENG_Status", status[1]).values[3], 1.0);
  EXPECT_EQ(fault_stats(*bridge_, 0).applied, 5u);
  EXPECT_NEAR(fault_stats(*bridge_, 0).first_s, 0.05, 1e-12);
  EXPECT_NEAR(fault_stats(*bridge_, 0).last_s, 0.09, 1e-12);
  EXPECT_EQ(fault_stats(*bridge_, 1).applied, 15u);
  EXPECT_EQ(fault_stats(*bridge_, 0).description, "MAP stuck at 123.45 from 0.05 s to 0.1 s");
  // In the event log: each start and end, the fault named in the catalog.
  const executive::EventCatalog catalog = bridge_->event_catalog();
  const auto inserted = events_.of(CanEventKind::fault_inserted), removed = events_.of(CanEventKind::fault_removed);
  ASSERT_EQ(inserted.size(), 4u);
  ASSERT_EQ(removed.size(), 2u);
  EXPECT_EQ(catalog.subjects.at(static_cast<std::size_t>(inserted[0].subject)),
            "fault 3: TurboSpeed stuck at its last value from 0.02 s to 0.06 s");
  EXPECT_EQ(inserted[0].step, 400);
  EXPECT_EQ(removed[0].step, 1200);
}

TEST_P(BridgeRun, FrameFaultsDropDelayAndBreakFramesFromTheirStartToTheirEnd) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.02, until_s: 0.05, frame: ENG_Intake, kind: drop},
      {at_s: 0.02, until_s: 0.05, frame: ENG_Lambda, kind: bad_checksum},
      {at_s: 0.02, until_s: 0.05, frame: ENG_Exhaust, kind: frozen_counter},
      {at_s: 0.02, until_s: 0.05, frame: ENG_Torque, kind: skipping_counter},
      {at_s: 0.02, until_s: 0.05, frame: ENG_Actuators, kind: wrong_length},
      {at_s: 0.02, until_s: 0.05, frame: ENG_Speed, kind: duplicate},
      {at_s: 0.02, until_s: 0.05, frame: HIL_Tick, kind: delay, cycles: 2}])"));
  ASSERT_EQ(run(0.1).steps_done, 2000);
  auto got = received(*peer_);
  auto frames = [&](const char* name) { return got[compiled_dbc().find(name)->id]; };
  EXPECT_EQ(frames("ENG_Intake").size(), 7u);  // 10 less the three at 20, 30 and 40 ms
  const auto lambda = frames("ENG_Lambda");
  ASSERT_EQ(lambda.size(), 10u);
  for (std::size_t j = 0; j < 10; ++j)
    EXPECT_EQ(decode("ENG_Lambda", lambda[j]).check, j >= 2 && j < 5 ? FrameCheck::bad_checksum : FrameCheck::ok) << j;
  std::vector<int> exhaust, torque;
  for (const can_frame& f : frames("ENG_Exhaust")) exhaust.push_back(decode("ENG_Exhaust", f).counter);
  for (const can_frame& f : frames("ENG_Torque")) torque.push_back(decode("ENG_Torque", f).counter);
  EXPECT_EQ(exhaust, (std::vector<int>{0, 0, 0, 1, 2}));  // 20 ms frames: those at 20 and 40 ms repeat the last
  EXPECT_EQ(torque, (std::vector<int>{0, 1, 3, 5, 7, 8, 9, 10, 11, 12}));
  const auto actuators = frames("ENG_Actuators");
  ASSERT_EQ(actuators.size(), 5u);
  for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(actuators[j].len, j == 1 || j == 2 ? 7 : 8) << j;
  EXPECT_EQ(frames("ENG_Speed").size(), 13u);
  std::vector<double> tick_times;
  for (const can_frame& f : frames("HIL_Tick")) tick_times.push_back(std::round(decode("HIL_Tick", f).values[0] * 1e3));
  EXPECT_EQ(tick_times, (std::vector<double>{0, 10, 0, 10, 20, 50, 60, 70, 80, 90}));  // 2 cycles late, then on time
  for (std::size_t i = 0; i < 7; ++i) EXPECT_EQ(fault_stats(*bridge_, i).applied, i == 2 || i == 4 ? 2u : 3u) << i;
}

// A received frame's faults act between the bus and the bridge's checks, by
// the tick it counts at: in lock-step each answer is seen at its tick, so
// which frames a fault breaks, and what the checks then count, is exact.
// The controller's counter at the answer to tick i (1, 2, ...) is i & 0xF.
TEST_P(BridgeRun, ReceivedFrameFaultsDropDelayCorruptAndFreezeTheFramesOfTheirTicks) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.05, until_s: 0.08, frame: ECU_Airpath, kind: delay, cycles: 2},
      {at_s: 0.05, until_s: 0.07, frame: ECU_Ignition, kind: bad_checksum},
      {at_s: 0.05, until_s: 0.07, frame: ECU_Fuel, kind: frozen_counter},
      {at_s: 0.05, until_s: 0.12, frame: BENCH_Dyno, kind: drop}])", lockstep(10.0)));
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 1000);
    return run(0.2, executive::Mode::lockstep);
  }();
  ASSERT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
  const std::int64_t tick = bridge_->tick_steps();
  ASSERT_EQ(tick, 200);
  // ECU_Airpath two cycles late at the ticks of 50, 60 and 70 ms: the frame of 30 ms, a counter
  // gone back (the fail-safe's closed throttle), then those of 40 and 60 ms in step; at 80 ms the
  // frame of its tick again, its counter a jump ahead.
  for (std::size_t k = 1; k < inputs_.throttle.size(); ++k) {
    const std::int64_t at = (static_cast<std::int64_t>(k) - 1) / tick * tick;  // the tick this step runs after
    const int answered = static_cast<int>(at / tick) + 1;
    const double want = at == 1000 || at == 1600 ? 0.0 : at == 1200 || at == 1400 ? TickController::throttle(answered - 2)
                                                                                 : TickController::throttle(answered);
    ASSERT_EQ(inputs_.throttle[k], want) << "step " << k;
  }
  EXPECT_EQ(rx("ECU_Airpath").counter_jumps, 2u);
  EXPECT_EQ(rx("ECU_Airpath").accepted, 18u);
  // ECU_Ignition's checksums at 50 and 60 ms: rejected and counted, one fail-safe entry.
  EXPECT_EQ(rx("ECU_Ignition").bad_checksum, 2u);
  EXPECT_EQ(rx("ECU_Ignition").failsafe_entries, 1u);
  EXPECT_DOUBLE_EQ(rx("ECU_Ignition").first_failsafe_s, 0.05);
  EXPECT_EQ(rx("ECU_Ignition").accepted, 18u);
  // ECU_Fuel's counter stays at 40 ms's (5) at 50 and 60 ms, then the ECU's 8: three jumps.
  EXPECT_EQ(rx("ECU_Fuel").counter_jumps, 3u);
  EXPECT_EQ(rx("ECU_Fuel").first_fault, RxFault::counter_jump);
  EXPECT_EQ(rx("ECU_Fuel").accepted, 17u);
  // BENCH_Dyno never seen from 50 to 110 ms: silent for its 50 ms timeout at the tick of 100 ms.
  EXPECT_EQ(rx("BENCH_Dyno").timeouts, 1u);
  EXPECT_DOUBLE_EQ(rx("BENCH_Dyno").first_failsafe_s, 0.1);
  EXPECT_EQ(rx("BENCH_Dyno").accepted, 13u);
  for (const char* name : {"ECU_Airpath", "ECU_Ignition", "ECU_Fuel", "BENCH_Dyno"}) {
    EXPECT_FALSE(rx(name).in_failsafe_at_end) << name;
    EXPECT_EQ(rx(name).wrong_length + rx(name).out_of_range, 0u) << name;
  }
  const std::uint64_t applied[] = {3, 2, 2, 7};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(fault_stats(*bridge_, i).applied, applied[i]) << i;
    EXPECT_DOUBLE_EQ(fault_stats(*bridge_, i).first_s, 0.05) << i;
  }
  EXPECT_DOUBLE_EQ(fault_stats(*bridge_, 3).last_s, 0.11);
  const auto inserted = events_.of(CanEventKind::fault_inserted), removed = events_.of(CanEventKind::fault_removed);
  ASSERT_EQ(inserted.size(), 4u);
  ASSERT_EQ(removed.size(), 4u);
  for (const auto& e : inserted) EXPECT_EQ(e.step, 1000);
  EXPECT_EQ(removed.back().step, 2400);
}

TEST_P(BridgeRun, ReceivedFramesDuplicatedCutShortOrSkippingCountAreFlaggedByTheChecks) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.05, until_s: 0.06, frame: ECU_Airpath, kind: duplicate},
      {at_s: 0.05, until_s: 0.06, frame: ECU_Ignition, kind: wrong_length},
      {at_s: 0.05, until_s: 0.07, frame: ECU_Fuel, kind: skipping_counter}])", lockstep(10.0)));
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 1000);
    return run(0.2, executive::Mode::lockstep);
  }();
  ASSERT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
  // The copy of 50 ms's ECU_Airpath repeats its counter; the frame of 60 ms is in step again.
  EXPECT_EQ(rx("ECU_Airpath").counter_jumps, 1u);
  EXPECT_EQ(rx("ECU_Airpath").accepted, 20u);
  EXPECT_EQ(rx("ECU_Ignition").wrong_length, 1u);
  EXPECT_EQ(rx("ECU_Ignition").accepted, 19u);
  // 6 + 1 after 5, 7 + 2 after 7, then the ECU's own 8 after 9.
  EXPECT_EQ(rx("ECU_Fuel").counter_jumps, 3u);
  EXPECT_EQ(rx("ECU_Fuel").accepted, 17u);
  EXPECT_EQ(fault_stats(*bridge_, 0).applied, 1u);
  EXPECT_EQ(fault_stats(*bridge_, 2).applied, 2u);
}

TEST_F(BridgeFixture, AFaultOnAFrameTheBindingsDoNotCarryIsRefusedNamingItsEntry) {
  try {
    open(Transport::memory, with_faults("[{at_s: 0, frame: ECU_Diag, kind: drop}]"));
    ADD_FAILURE() << "no error";
  } catch (const FaultError& e) {  // the DBC has it; these bindings neither send nor receive it
    EXPECT_NE(std::string(e.what()).find("faults.yaml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fault on ECU_Diag: it is neither sent nor received"), std::string::npos)
        << e.what();
  }
}

// The run's log of the bus (EventSink::on_frame): every frame sent, as it went out, and every
// command frame received, as it came in, each at the step it was sent at or counts at.
TEST_P(BridgeRun, EveryFrameSentAndReceivedGoesToTheSinkWithItsStepAndBytes) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.02, until_s: 0.03, frame: ENG_Intake, kind: drop},
      {at_s: 0.02, until_s: 0.03, frame: ECU_Fuel, kind: bad_checksum}])", lockstep(10.0)));
  EXPECT_TRUE(bridge_->event_catalog().frames);
  {
    TickController ecu(*peer_, 1000);
    ASSERT_EQ(run(0.05, executive::Mode::lockstep).end, executive::RunResult::End::completed);
  }
  std::vector<executive::BusFrame> sent, received;
  for (const executive::BusFrame& f : events_.frames) (f.transmitted ? sent : received).push_back(f);
  std::uint64_t total_sent = 0;
  for (const TxFrameStats& t : bridge_->stats().transmit) total_sent += t.sent;
  ASSERT_EQ(sent.size(), total_sent);
  EXPECT_EQ(std::count_if(sent.begin(), sent.end(), [](const auto& f) { return f.id == 0x102; }), 4);  // 20 ms lost
  std::int64_t last_step = 0;
  for (const executive::BusFrame& f : sent) {
    const MessageCodec* m = nullptr;
    for (const MessageCodec& c : compiled_dbc().messages)
      if (c.id == f.id) m = &c;
    ASSERT_NE(m, nullptr) << f.id;
    EXPECT_EQ(f.step % std::llround(m->cycle_ms * 1e-3 / cfg_.communication_step_s), 0) << m->name;
    EXPECT_GE(f.step, last_step);
    last_step = f.step;
    EXPECT_EQ(f.length, 8);
    std::vector<double> v(m->signals.size());
    EXPECT_EQ(decode_frame(*m, f.data.data(), f.length, v.data()).check, FrameCheck::ok) << m->name;
    if (m->name == std::string(kTickFrame)) {
      EXPECT_NEAR(v[0], static_cast<double>(f.step) * 50e-6, 5e-4 + 1e-9);
    }
  }
  // The controller's four answers per tick, at that tick, bytes as it sent them: ECU_Fuel's at
  // 20 ms too, which the injector then broke.
  ASSERT_EQ(received.size(), 4u * 5);
  for (std::size_t j = 0; j < received.size(); ++j) {
    const int answered = static_cast<int>(j / 4) + 1;
    const auto counter = static_cast<std::uint8_t>(answered & 0x0F);
    const can_frame want = std::array{command_frame("ECU_Airpath", {TickController::throttle(answered), 50.0, 10.0, 5.0}, counter),
                                      command_frame("ECU_Ignition", {20.0, 21.0, 22.0, 23.0}, counter),
                                      command_frame("ECU_Fuel", {10.0, 11.0, 12.5, 13.0}, counter),
                                      command_frame("BENCH_Dyno", {2500.0, 0.0}, counter)}[j % 4];
    EXPECT_EQ(received[j].step, (answered - 1) * 200) << j;
    EXPECT_EQ(received[j].id, want.can_id) << j;
    EXPECT_FALSE(received[j].extended);
    ASSERT_EQ(received[j].length, 8) << j;
    EXPECT_EQ(std::memcmp(received[j].data.data(), want.data, 8), 0) << j;
  }
  EXPECT_EQ(rx("ECU_Fuel").bad_checksum, 1u);
}

TEST_P(BridgeRun, AStuckActuatorIgnoresItsCommandsAndAFaultyOneScalesThem) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.05, until_s: 0.1, command: ThrottleCmd, kind: stuck},
      {at_s: 0.0, command: FuelMassCyl3, kind: gain, gain: 0.5}])", lockstep(10.0)));
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 1000);
    return run(0.2, executive::Mode::lockstep);
  }();
  ASSERT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
  const std::int64_t tick = bridge_->tick_steps();
  for (std::size_t k = 1; k < inputs_.throttle.size(); ++k) {
    const int answered = static_cast<int>((static_cast<std::int64_t>(k) - 1) / tick) + 1;
    const std::int64_t at = (answered - 1) * tick;  // the tick whose answer this step runs with
    const bool jammed = at >= 1000 && at < 2000;
    ASSERT_EQ(inputs_.throttle[k], TickController::throttle(jammed ? 5 : answered)) << "step " << k;
  }
  EXPECT_NEAR(input("cyl3.fuel_mass"), 0.5 * 12.5e-6, 1e-15);
  EXPECT_NEAR(input("cyl4.fuel_mass"), 13.0e-6, 1e-15);
  EXPECT_EQ(fault_stats(*bridge_, 0).applied, 5u);  // the answers to the ticks at 50 .. 90 ms
}

// The plant's faults act on model inputs from the tick of their start to
// that of their end, in the same lock-step ticks as the commands.
TEST_P(BridgeRun, APlantFaultDrivesItsModelInputFromItsStartToItsEnd) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.05, until_s: 0.1, input: cyl2.misfire, kind: stuck, value: 1},
      {at_s: 0.05, input: airpath.boost_leak_area, kind: drift, rate: 1.0e-3}])", lockstep(10.0)));
  EXPECT_EQ(input("cyl2.misfire"), 0.0);  // healthy: the port's start, no config gives it
  const executive::RunResult r = [&] {
    TickController ecu(*peer_, 1000);
    return run(0.2, executive::Mode::lockstep);
  }();
  ASSERT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
  const std::int64_t tick = bridge_->tick_steps();
  ASSERT_EQ(inputs_.misfire.size(), 4000u);
  for (std::size_t k = 1; k < inputs_.misfire.size(); ++k) {
    const std::int64_t at = (static_cast<std::int64_t>(k) - 1) / tick * tick;  // the tick this step runs after
    ASSERT_EQ(inputs_.misfire[k], at >= 1000 && at < 2000 ? 1.0 : 0.0) << "step " << k;
    ASSERT_NEAR(inputs_.leak[k], at >= 1000 ? 1.0e-3 * (static_cast<double>(at) * 50e-6 - 0.05) : 0.0, 1e-15)
        << "step " << k;
  }
  EXPECT_EQ(fault_stats(*bridge_, 0).applied, 5u);  // the ticks at 50 .. 90 ms
  EXPECT_DOUBLE_EQ(fault_stats(*bridge_, 0).first_s, 0.05);
  EXPECT_DOUBLE_EQ(fault_stats(*bridge_, 0).last_s, 0.09);
}

TEST_F(BridgeFixture, APlantFaultOnACommandedInputIsRefusedNamingTheCommand) {
  try {
    open(Transport::memory, with_faults("[{at_s: 0, input: airpath.throttle_cmd, kind: stuck, value: 50}]"));
    ADD_FAILURE() << "no error";
  } catch (const FaultError& e) {  // the injector's: the list itself reads fine
    EXPECT_NE(std::string(e.what()).find("faults.yaml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("use 'command: ThrottleCmd'"), std::string::npos) << e.what();
  }
}

TEST_P(BridgeRun, AJammedActuatorStaysPutThroughTheFailSafe) {
  open(GetParam(), with_faults(R"([
      {at_s: 0.0, command: ThrottleCmd, kind: stuck},
      {at_s: 0.0, command: WastegateCmd, kind: stuck, value: 0.0}])"));
  run(0.1);  // no ECU: the fail-safes after 50 ms
  EXPECT_EQ(rx("ECU_Airpath").failsafe_entries, 1u);
  EXPECT_DOUBLE_EQ(input("airpath.throttle_cmd"), 12.0);  // where the run started it, not the fail-safe's 0
  EXPECT_DOUBLE_EQ(input("airpath.wastegate_cmd"), 0.0);  // stuck shut, not the fail-safe's open
  EXPECT_DOUBLE_EQ(input("cyl3.fuel_mass"), 0.0);         // the others go to theirs
}

TEST(FaultList, ErrorsNameTheEntryTheKeyAndWhatWasExpected) {
  auto error = [](const char* yaml) {
    try {
      read_faults(YAML::Load(yaml), "s.yaml", "faults", compiled_dbc(), engine_inputs());
    } catch (const config::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto has = [](const std::string& text, const char* part) { return text.find(part) != std::string::npos; };
  std::string e = error("[{at_s: 1, signal: Lamda, kind: stuck}]");
  EXPECT_TRUE(has(e, "s.yaml:1:") && has(e, "'faults[0].signal'") && has(e, "did you mean 'Lambda'")) << e;
  e = error("[{at_s: 1, signal: ThrottleCmd, kind: stuck}]");
  EXPECT_TRUE(has(e, "it is one it receives (use 'command:')")) << e;
  e = error("[{at_s: 1, command: ThrottleCmd, kind: noise, sigma: 1}]");
  EXPECT_TRUE(has(e, "'faults[0].kind'") && has(e, "stuck, offset, gain")) << e;
  e = error("[{at_s: 2, until_s: 1, frame: ENG_Speed, kind: drop}]");
  EXPECT_TRUE(has(e, "'faults[0].until_s'") && has(e, "expected after at_s (2 s)")) << e;
  e = error("[{at_s: 1, signal: MAP, kind: offset}]");
  EXPECT_TRUE(has(e, "'faults[0].offset'") && has(e, "missing")) << e;
  e = error("[{at_s: 1, frame: ENG_Speed, kind: drop, value: 3}]");
  EXPECT_TRUE(has(e, "value")) << e;
  e = error("[{at_s: 1, frame: ECU_Fuell, kind: drop}]");
  EXPECT_TRUE(has(e, "s.yaml:1:") && has(e, "'faults[0].frame'") && has(e, "not a frame of") &&
              has(e, "did you mean 'ECU_Fuel'")) << e;
  EXPECT_EQ(error("[{at_s: 1, frame: ECU_Fuel, kind: frozen_counter}]"), "no error");  // received: the DBC says so
  e = error("[{at_s: 1, signal: MAP, frame: ENG_Intake, kind: drop}]");
  EXPECT_TRUE(has(e, "exactly one of 'signal'")) << e;
  e = error("{at_s: 1}");
  EXPECT_TRUE(has(e, "expected a list of faults")) << e;
  e = error("[{at_s: 1, input: cyl2.misfir, kind: stuck, value: 1}]");
  EXPECT_TRUE(has(e, "'faults[0].input'") && has(e, "not an external input") && has(e, "did you mean 'cyl2.misfire'"))
      << e;
  e = error("[{at_s: 1, input: cyl2.misfire, kind: noise, sigma: 1}]");
  EXPECT_TRUE(has(e, "'faults[0].kind'") && has(e, "stuck, offset, gain, drift")) << e;
}

TEST(FaultValue, NoiseIsSeededPerStepAndHasItsSigma) {
  Fault f;
  f.kind = FaultKind::noise;
  f.sigma = 2.0;
  f.seed = 7;
  double unused = 0.0;
  double sum = 0.0, sum2 = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double v = faulted_value(f, 10.0, 0.0, 0.0, 0.01, k, 0.0, unused);
    EXPECT_EQ(v, faulted_value(f, 10.0, 0.0, 0.0, 0.01, k, 0.0, unused));  // the same draw for the same step
    sum += v - 10.0, sum2 += (v - 10.0) * (v - 10.0);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  EXPECT_NEAR(std::sqrt(sum2 / n), 2.0, 0.05);
  const double seven = faulted_value(f, 10.0, 0.0, 0.0, 0.01, 3, 0.0, unused);
  f.seed = 8;
  EXPECT_NE(faulted_value(f, 10.0, 0.0, 0.0, 0.01, 3, 0.0, unused), seven);
}

TEST(FaultValue, ADriftGrowsFromTheStartAndALagFollowsWithItsTimeConstant) {
  Fault drift;
  drift.kind = FaultKind::drift;
  drift.rate = -2.0;  // kPa per s
  double unused = 0.0;
  EXPECT_DOUBLE_EQ(faulted_value(drift, 50.0, 6.5, 5.0, 0.01, 0, 0.0, unused), 47.0);
  Fault lag;
  lag.kind = FaultKind::lag;
  lag.tau_s = 0.5;
  double state = 1.0;  // the value at the start
  double v = 0.0;
  for (int i = 0; i < 50; ++i) v = faulted_value(lag, 2.0, 0.0, 0.0, 0.01, i, 0.0, state);  // 0.5 s of a step to 2
  EXPECT_NEAR(v, 2.0 - std::exp(-1.0), 1e-12);
}

// Random fault lists (seeded, so a failure names its list and repeats):
// every run completes or ends on the solver-failure path with the
// partition, time and flag, never a crash or a NaN frame left unsaid.
TEST_F(BridgeFixture, RandomFaultListsEndEveryRunCleanly) {
  std::mt19937 rng(20261216);
  const Dbc& dbc = compiled_dbc();
  std::vector<std::string> tx_signals, rx_signals, frames;
  for (const MessageCodec& m : dbc.messages) {
    for (const SignalInfo& si : m.signals) (m.direction == Direction::transmit ? tx_signals : rx_signals).emplace_back(si.name);
    frames.emplace_back(m.name);
  }
  auto pick = [&](const std::vector<std::string>& v) { return v[rng() % v.size()]; };
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (int trial = 0; trial < 12; ++trial) {
    std::ostringstream yaml;
    yaml << "[";
    for (int n = 1 + static_cast<int>(rng() % 4), i = 0; i < n; ++i) {
      yaml << (i ? ", " : "") << "{at_s: " << uniform(0.0, 1.0);
      if (rng() % 2) yaml << ", until_s: " << uniform(1.01, 2.0);
      switch (rng() % 4) {
        case 0: {
          static const char* const kinds[] = {"stuck", "offset", "gain", "noise", "out_of_range", "drift", "lag"};
          const std::string kind = kinds[rng() % 7];
          yaml << ", signal: " << pick(tx_signals) << ", kind: " << kind;
          if (kind == "stuck") yaml << ", value: " << uniform(-1e4, 1e4);
          if (kind == "offset") yaml << ", offset: " << uniform(-1e3, 1e3);
          if (kind == "gain") yaml << ", gain: " << uniform(-10, 10);
          if (kind == "noise") yaml << ", sigma: " << uniform(0, 100) << ", seed: " << rng();
          if (kind == "drift") yaml << ", rate: " << uniform(-1e3, 1e3);
          if (kind == "lag") yaml << ", tau_s: " << uniform(0.001, 2);
          break;
        }
        case 1: {
          static const char* const kinds[] = {"drop", "delay", "bad_checksum", "frozen_counter", "skipping_counter",
                                              "wrong_length", "duplicate"};
          const std::string kind = kinds[rng() % 7];
          yaml << ", frame: " << pick(frames) << ", kind: " << kind;
          if (kind == "delay") yaml << ", cycles: " << 1 + rng() % 64;
          break;
        }
        case 2: {
          // The plant's own: misfires, injectors from clogged to far over, leaks up to a lost hose.
          static const char* const inputs[] = {"cyl1.misfire", "cyl3.injector_flow_fraction", "airpath.boost_leak_area"};
          static const double highs[] = {1.0, 3.0, 2e-3};
          const std::size_t which = rng() % 3;
          yaml << ", input: " << inputs[which] << ", kind: stuck, value: " << uniform(0.0, highs[which]);
          break;
        }
        default: {
          // The plant's extremes: throttle wide open, no fuel, spark far off, all at once.
          static const char* const kinds[] = {"stuck", "offset", "gain"};
          const std::string kind = kinds[rng() % 3];
          yaml << ", command: " << pick(rx_signals) << ", kind: " << kind;
          if (kind == "stuck" && rng() % 2) yaml << ", value: " << uniform(-50, 300);
          if (kind == "offset") yaml << ", offset: " << uniform(-100, 100);
          if (kind == "gain") yaml << ", gain: " << uniform(0, 5);
        }
      }
      yaml << "}";
    }
    yaml << "]";
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + yaml.str());
    peer_.reset();
    bridge_.reset();
    log_ = {};
    events_ = {};
    try {
      open(Transport::memory, with_faults(yaml.str().c_str(), lockstep(10.0)));
    } catch (const Error& e) {  // the list's (config::ConfigError) or the injector's (FaultError)
      EXPECT_EQ(e.kind(), ErrorKind::configuration);
      // A wrong_length that is the frame's own, a signal with no raw value past its range: refused, named.
      EXPECT_NE(std::string(e.what()).find("faults.yaml:1:"), std::string::npos) << e.what();
      continue;
    }
    TickController ecu(*peer_, 1000);
    const executive::RunResult r = run(2.0, executive::Mode::lockstep);
    if (r.end == executive::RunResult::End::solver_failed) {
      EXPECT_FALSE(r.end_reason.empty());
    } else {
      EXPECT_EQ(r.end, executive::RunResult::End::completed) << r.end_reason;
    }
    for (const FaultStats& f : bridge_->stats().faults) {
      if (f.applied) {
        EXPECT_LE(f.first_s, f.last_s) << f.description;
      }
    }
    for (ReceivedFrame f{}; peer_->receive(f);) EXPECT_LE(f.frame.len, 8) << f.frame.can_id;
  }
}

INSTANTIATE_TEST_SUITE_P(Transports, BridgeRun, ::testing::Values(Transport::memory, Transport::socketcan),
                         [](const ::testing::TestParamInfo<Transport>& info) { return transport_name(info.param); });

std::string fault_name(const ::testing::TestParamInfo<std::tuple<Transport, int>>& info) {
  static const char* const names[] = {"WrongLength", "BadChecksum", "CounterJump", "OutOfRange"};
  return transport_name(std::get<0>(info.param)) + names[std::get<1>(info.param)];
}
INSTANTIATE_TEST_SUITE_P(Faults, MalformedFrame,
                         ::testing::Combine(::testing::Values(Transport::memory, Transport::socketcan),
                                            ::testing::Range(0, 4)),
                         fault_name);

}  // namespace
}  // namespace hilsim::can_bridge
