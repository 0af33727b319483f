#include "hilsim/can_bridge/can_bridge.hpp"

#include <linux/can/error.h>
#include <poll.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <sstream>
#include <iomanip>
#include <numeric>
#include <span>

#include "hilsim/config/yaml_schema.hpp"

namespace hilsim::can_bridge {

namespace {

// A transmitted frame's values in a ring slot: those of its signals that
// are ports (the others the I/O thread makes itself).
std::size_t port_values(const TxFrame& f) {
  return static_cast<std::size_t>(
      std::count_if(f.signals.begin(), f.signals.end(), [](const TxSource& s) { return s.kind == TxSource::port; }));
}

std::size_t port_values(const std::vector<TxFrame>& frames) {
  std::size_t n = 0;
  for (const TxFrame& f : frames) n += port_values(f);
  return n;
}

}  // namespace

const char* to_string(RxFault fault) {
  switch (fault) {
    case RxFault::none: return "none";
    case RxFault::timeout: return "timeout";
    case RxFault::wrong_length: return "wrong length";
    case RxFault::bad_checksum: return "bad checksum";
    case RxFault::counter_jump: return "counter jump";
    case RxFault::out_of_range: return "out of range";
  }
  return "?";
}

const char* to_string(CanEventKind kind) {
  switch (kind) {
    case CanEventKind::fault: return "fault";
    case CanEventKind::failsafe_left: return "failsafe_left";
    case CanEventKind::bus_error: return "bus_error";
    case CanEventKind::status: return "status";
    case CanEventKind::fault_inserted: return "fault_inserted";
    case CanEventKind::fault_removed: return "fault_removed";
  }
  return "?";
}

CanBridge::CanBridge(std::unique_ptr<CanTransport> transport, Bindings bindings, executive::CoupledSystem& system,
                     CanBridgeSettings settings)
    : transport_(std::move(transport)),
      bindings_(std::move(bindings)),
      system_(system),
      settings_(settings),
      h_s_(system.communication_step_s()),
      clock_(*settings_.clock),
      epoch_ns_(clock_.now_ns()),
      ring_(std::max<std::size_t>(settings_.queue_ticks, 1), kTickHeader + port_values(bindings_.transmit)) {
  event_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (event_fd_ < 0) throw CanError(std::string("eventfd: ") + std::strerror(errno));

  // One tick serves every frame: the gcd of all cycles, in steps.
  std::int64_t g = 0;
  for (const TxFrame& f : bindings_.transmit) {
    g = std::gcd(g, f.period_steps);
    status_steps_ = std::max(status_steps_, f.period_steps);
  }
  for (const RxFrame& f : bindings_.receive)
    g = std::gcd(g, std::max<std::int64_t>(1, std::llround(f.message->cycle_ms * 1e-3 / h_s_)));
  tick_steps_ = std::max<std::int64_t>(g, 1);

  for (const TxFrame& f : bindings_.transmit) {
    TxFrameStats st;
    st.name = f.message->name;
    for (std::size_t i = 0; i < f.signals.size(); ++i)
      st.signals.push_back({std::string(f.message->signals[i].name), f.signals[i].name,
                            std::string(f.message->signals[i].unit), f.signals[i].to_dbc.scale,
                            f.signals[i].to_dbc.offset, 0.0});
    st.id = f.message->id;
    st.cycle_ms = f.message->cycle_ms;
    stats_.transmit.push_back(std::move(st));
  }
  for (const RxFrame& f : bindings_.receive) {
    RxFrameStats st;
    st.name = f.message->name;
    for (std::size_t i = 0; i < f.signals.size(); ++i) {
      // Reported the way round of the transmitted ones: DBC = model * scale + offset.
      const Conversion& c = f.signals[i].to_model;
      st.signals.push_back({std::string(f.message->signals[i].name), system.externals()[f.signals[i].external].name,
                            std::string(f.message->signals[i].unit), 1.0 / c.scale, -c.offset / c.scale,
                            f.signals[i].hold ? std::nan("") : f.signals[i].failsafe_dbc});
    }
    st.id = f.message->id;
    st.cycle_ms = f.message->cycle_ms;
    st.timeout_s = f.timeout_s;
    stats_.receive.push_back(std::move(st));
  }
  for (std::size_t f = 0; f < bindings_.transmit.size(); ++f) {
    tx_.push_back({&bindings_.transmit[f], f, &stats_.transmit[f], port_values(bindings_.transmit[f])});
  }
  // HIL_Tick goes out last in its tick: what comes before it is the tick's.
  const auto tick = std::find_if(tx_.begin(), tx_.end(),
                                 [](const TxState& t) { return std::string(t.frame->message->name) == kTickFrame; });
  if (tick != tx_.end()) std::rotate(tick, tick + 1, tx_.end());
  else if (settings_.lockstep)
    throw config::ConfigError(bindings_.file + ": lock-step (run.mode: lockstep) needs the tick frame " + kTickFrame +
                              " under 'transmit:' (HIL_Tick: {SimTime: bridge.sim_time}): controllers answer it");
  for (std::size_t r = 0; r < bindings_.receive.size(); ++r) {
    rx_.push_back({&bindings_.receive[r], &stats_.receive[r]});
    rx_.back().period_steps = std::max<std::int64_t>(1, std::llround(bindings_.receive[r].message->cycle_ms * 1e-3 / h_s_));
  }
  faults_.emplace(settings_.faults, bindings_, system_, h_s_, settings_.lockstep, stats_.faults);
  decoded_.resize(kMaxSignals);
  tx_values_.resize(kMaxSignals);
  stats_.interface_name = transport_->interface_name();
  stats_.bindings_file = bindings_.file;
}

CanBridge::~CanBridge() {
  stop();
  if (event_fd_ >= 0) ::close(event_fd_);
}

executive::EventCatalog CanBridge::event_catalog() const {
  executive::EventCatalog c{"can_bridge", {}, {}, {}, {}, {std::begin(kEventValues), std::end(kEventValues)}, true};
  for (auto k : {CanEventKind::fault, CanEventKind::failsafe_left, CanEventKind::bus_error, CanEventKind::status,
                 CanEventKind::fault_inserted, CanEventKind::fault_removed})
    c.kinds.push_back(to_string(k));
  for (const RxFrameStats& f : stats_.receive) {
    c.subjects.push_back(f.name);
    c.subject_ids.push_back(f.id);
  }
  for (std::size_t i = 0; i < stats_.faults.size(); ++i) {
    c.subjects.push_back("fault " + std::to_string(i) + ": " + stats_.faults[i].description);
    c.subject_ids.push_back(static_cast<std::uint32_t>(i));
  }
  for (auto f : {RxFault::timeout, RxFault::wrong_length, RxFault::bad_checksum, RxFault::counter_jump,
                 RxFault::out_of_range})
    c.details.push_back(to_string(f));
  return c;
}

void CanBridge::start(const executive::Executive& exec, executive::EventSink* events, std::size_t producer) {
  exec_ = &exec;
  events_ = events;
  producer_ = producer;
  io_ = std::thread([this] {
    executive::RtRequest rt = settings_.io_thread;
    // vcan delivers the frames sent from one CPU in order, but not those of two:
    // a frame can wait in one CPU's backlog while a later one, sent after the
    // thread moved, overtakes it (bench/results.md). Lock-step promises each
    // tick's frames before its HIL_Tick, so an unpinned thread stays where it starts.
    if (settings_.lockstep && rt.core < 0) rt.core = ::sched_getcpu();
    const int err = errno;
    stats_.io_thread = executive::make_current_thread_realtime(rt);
    if (settings_.lockstep && rt.core < 0)
      stats_.io_thread.warnings.push_back(std::string("sched_getcpu failed (") + std::strerror(err) +
                                          "): the I/O thread is not pinned, so a tick's frames may reach the "
                                          "controller out of order; set can.cpu");
    io_loop();
  });
}

void CanBridge::stop() {
  if (!io_.joinable()) return;
  stopping_.store(true);
  // No worker waits at the gate any more (the run is over); none may.
  open_gate(kNoGate);
  const std::uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(event_fd_, &one, sizeof one);
  io_.join();
  stats_.bus.ticks_dropped = ticks_dropped_.load();
  for (RxState& r : rx_) r.stats->in_failsafe_at_end = r.failsafe;
}

// Worker 0, in the periodic path: a copy into the ring and one eventfd
// write per tick; no allocation, no lock, no wait.
void CanBridge::on_step_end(std::int64_t k, const executive::CoupledSystem& system) {
  if (k % tick_steps_ != 0) return;
  const std::span<double> slot = ring_.claim();
  if (slot.empty()) {
    ticks_dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  slot[0] = static_cast<double>(k);
  slot[1] = static_cast<double>(clock_.now_ns() - epoch_ns_);
  double* v = slot.data() + kTickHeader;
  for (const TxState& t : tx_)
    for (const TxSource& s : t.frame->signals)
      if (s.kind == TxSource::port) *v++ = system.outputs(s.partition, k)[s.output];
  ring_.commit();
  const std::uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(event_fd_, &one, sizeof one);  // EAGAIN only if 2^64 - 1 pending
}

void CanBridge::io_loop() {
  // In lock-step the socket is read only while a tick waits for its answer
  // (await_answer): commands then count at the step after the tick, never
  // at whatever step the workers happen to be at.
  pollfd fds[2] = {{event_fd_, POLLIN, 0}, {transport_->fd(), POLLIN, 0}};
  const nfds_t watched = settings_.lockstep ? 1 : 2;
  while (!stopping_.load() && !gate_failed_.load()) {
    // Bounded so that a stop is seen even if no wake-up arrives.
    if (::poll(fds, watched, 100) < 0 && errno != EINTR) break;
    if (fds[0].revents & POLLIN) {
      std::uint64_t pending;
      [[maybe_unused]] ssize_t n = ::read(event_fd_, &pending, sizeof pending);
    }
    if (!settings_.lockstep) drain_socket(std::max<std::int64_t>(system_.published_step(), 0));
    drain_ticks();
  }
  if (!gate_failed_.load()) drain_ticks();  // whatever the last steps published
}

void CanBridge::drain_ticks() {
  // The slot is the bridge's until pop(): the worker cannot overwrite it.
  for (std::span<const double> r = ring_.front(); !r.empty(); ring_.pop(), r = ring_.front()) {
    const auto k = static_cast<std::int64_t>(r[0]);
    faults_->at_tick(k, *this);
    send_frames(k, epoch_ns_ + static_cast<std::int64_t>(r[1]), r.data() + kTickHeader);
    if (settings_.lockstep && !await_answer(k)) return;
    check_timeouts(k);
    if (settings_.lockstep) open_gate(k + 1);
  }
}

bool CanBridge::await_answer(std::int64_t k) {
  for (RxState& r : rx_) r.arrived = false;
  const std::int64_t deadline = clock_.now_ns() + std::llround(settings_.lockstep_timeout_s * 1e9);
  for (;;) {
    drain_socket(k);
    const RxState* missing = nullptr;
    for (const RxState& r : rx_)
      if (k % r.period_steps == 0 && !r.arrived) missing = missing ? missing : &r;
    if (!missing) return true;
    const std::int64_t left_ns = deadline - clock_.now_ns();
    if (stopping_.load()) return false;
    if (left_ns <= 0) {
      std::ostringstream why;
      why << "lock-step: no " << missing->frame->message->name << " (0x" << std::hex << missing->frame->message->id
          << std::dec << ") within " << settings_.lockstep_timeout_s << " s of the tick at t = " << std::fixed
          << std::setprecision(3) << static_cast<double>(k) * h_s_ << " s (step " << k
          << "): the controller must answer each " << kTickFrame << " with its command frames";
      failure_ = why.str();
      gate_failed_.store(true);
      open_gate(kNoGate);
      return false;
    }
    pollfd p{transport_->fd(), POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left_ns / 1'000'000 + 1, 100)));
  }
}

void CanBridge::open_gate(std::int64_t first_step) {
  released_.store(first_step, std::memory_order_release);
  released_.notify_all();
}

bool CanBridge::wait_open(std::int64_t k, const std::atomic<bool>& abort) {
  // Blocks in the kernel (futex): a lock-step worker has no deadline, and
  // the I/O thread may share its CPU. A failing gate, and the stop after
  // the run, set kNoGate; another worker's abort is seen at the latest
  // when the bridge gives up on the tick.
  for (std::int64_t seen = released_.load(std::memory_order_acquire); seen < k;
       seen = released_.load(std::memory_order_acquire)) {
    if (abort.load(std::memory_order_relaxed)) return false;
    released_.wait(seen, std::memory_order_acquire);
  }
  return !gate_failed_.load();
}

std::string CanBridge::failure() const { return gate_failed_.load() ? failure_ : "lock-step: the run ended"; }

void CanBridge::send_frames(std::int64_t k, std::int64_t published_ns, const double* values) {
  bool any_failsafe = false;
  for (const RxState& r : rx_) any_failsafe |= r.failsafe;
  for (TxState& t : tx_) {
    const TxFrame& frame = *t.frame;
    const double* port_value = values;
    values += t.port_values;
    if (k % frame.period_steps != 0) continue;
    bool clamped = false;
    for (std::size_t i = 0; i < frame.signals.size(); ++i) {
      const TxSource& s = frame.signals[i];
      double v = 0.0;
      switch (s.kind) {
        case TxSource::port: v = s.to_dbc(*port_value++); break;
        case TxSource::sim_time: v = static_cast<double>(k) * h_s_; break;
        case TxSource::overruns: v = exec_ ? static_cast<double>(exec_->overruns()) : 0.0; break;
        case TxSource::failsafe_active: v = any_failsafe ? 1.0 : 0.0; break;
        case TxSource::fault_active: v = faults_->any_active() ? 1.0 : 0.0; break;
      }
      bool beyond = false;
      v = faults_->transmitted_value(t.binding, i, v, k, beyond);
      // Saturate into the DBC range: beyond it the raw value would wrap.
      const SignalInfo& info = frame.message->signals[i];
      const double c = beyond ? v : std::isnan(v) ? info.minimum : std::clamp(v, info.minimum, info.maximum);
      clamped |= c != v;
      tx_values_[i] = c;
    }
    // The frame's own faults: which counter, what happens to its bytes.
    const int counter_step = faults_->counter_step(t.binding);
    int copies = 1;
    std::uint8_t length = frame.message->length;
    // t.counter is the next frame's: frozen sends the last one again (and
    // keeps it next), skipping leaves one out.
    const auto counter = static_cast<std::uint8_t>((t.counter + (counter_step == 0 ? 15 : counter_step - 1)) & 0x0F);
    std::array<std::uint8_t, 8> data{};
    encode_frame(*frame.message, tx_values_.data(), counter, data);
    if (counter_step != 0) t.counter = static_cast<std::uint8_t>((counter + 1) & 0x0F);
    faults_->transmitted_frame(t.binding, k, data, length, copies);
    TxFrameStats& st = *t.stats;
    can_frame out{};
    out.can_id = frame.message->id | (frame.message->extended ? CAN_EFF_FLAG : 0u);
    out.len = length;
    std::memcpy(out.data, data.data(), length);
    st.clamped += clamped;
    for (int c = 0; c < copies; ++c) {
      const std::int64_t now = clock_.now_ns();
      switch (transport_->send(out)) {
        case SendResult::sent:
          if (st.sent > 0) st.interval.record(now - t.last_send_ns);
          t.last_send_ns = now;
          st.latency.record(now - published_ns);
          ++st.sent;
          record(out, k, true);
          break;
        case SendResult::queue_full: ++st.queue_full; break;
        case SendResult::failed: ++st.failed; break;
      }
    }
  }
  if (k % status_steps_ == 0) emit(CanEventKind::status, k);
}

void CanBridge::fault_changed(std::size_t index, bool inserted, std::int64_t k) {
  emit(inserted ? CanEventKind::fault_inserted : CanEventKind::fault_removed, k,
       static_cast<std::int32_t>(rx_.size() + index));
}

void CanBridge::emit(CanEventKind kind, std::int64_t k, std::int32_t r, RxFault fault) {
  if (!events_) return;
  std::uint64_t sent = 0, accepted = 0, faults = 0, dropped = 0;
  for (const TxFrameStats& f : stats_.transmit) {
    sent += f.sent;
    dropped += f.queue_full;
  }
  for (const RxFrameStats& f : stats_.receive) {
    accepted += f.accepted;
    faults += f.timeouts + f.wrong_length + f.bad_checksum + f.counter_jumps + f.out_of_range;
  }
  dropped += ticks_dropped_.load(std::memory_order_relaxed) + stats_.bus.kernel_drops;
  executive::RunEvent e;
  e.kind = static_cast<std::uint16_t>(kind);
  e.subject = r;
  // Details are the faults in RxFault's order after `none`.
  e.detail = fault == RxFault::none ? -1 : static_cast<std::int32_t>(fault) - 1;
  e.step = k;
  e.values = {static_cast<double>(sent), static_cast<double>(accepted), static_cast<double>(faults),
              static_cast<double>(stats_.bus.error_frames), static_cast<double>(dropped)};
  events_->on_event(producer_, e);
}

void CanBridge::record(const can_frame& f, std::int64_t k, bool transmitted) {
  if (!events_) return;
  executive::BusFrame b;
  b.step = k;
  b.extended = (f.can_id & CAN_EFF_FLAG) != 0;
  b.id = f.can_id & (b.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  b.transmitted = transmitted;
  b.length = std::min<std::uint8_t>(f.len, CAN_MAX_DLEN);
  std::memcpy(b.data.data(), f.data, b.length);
  events_->on_frame(producer_, b);
}

void CanBridge::check_timeouts(std::int64_t k) {
  for (std::size_t r = 0; r < rx_.size(); ++r)
    if (!rx_[r].failsafe &&
        static_cast<double>(k - rx_[r].last_valid_step) * h_s_ > rx_[r].frame->timeout_s * (1.0 + 1e-9))
      enter_failsafe(r, RxFault::timeout, k);
}

void CanBridge::enter_failsafe(std::size_t r, RxFault why, std::int64_t k) {
  RxState& state = rx_[r];
  RxFrameStats& st = *state.stats;
  switch (why) {
    case RxFault::timeout: ++st.timeouts; state.resync = true; break;
    case RxFault::wrong_length: ++st.wrong_length; state.resync = true; break;
    case RxFault::bad_checksum: ++st.bad_checksum; state.resync = true; break;
    case RxFault::counter_jump: ++st.counter_jumps; break;
    case RxFault::out_of_range: ++st.out_of_range; break;
    case RxFault::none: return;
  }
  emit(CanEventKind::fault, k, static_cast<std::int32_t>(r), why);
  if (state.failsafe) return;
  state.failsafe = true;
  ++st.failsafe_entries;
  if (st.first_failsafe_s < 0) {
    st.first_failsafe_s = static_cast<double>(std::max<std::int64_t>(k, 0)) * h_s_;
    st.first_fault = why;
  }
  for (std::size_t i = 0; i < state.frame->signals.size(); ++i) {
    const RxSignal& s = state.frame->signals[i];
    double v = s.failsafe_dbc;
    if (!s.hold && faults_->received_command(r, i, v, k, false)) system_.set_input(s.external, s.to_model(v));
  }
}

void CanBridge::drain_socket(std::int64_t k) {
  ReceivedFrame f{};
  while (transport_->receive(f)) {
    stats_.bus.kernel_drops = f.kernel_drops;
    handle(f, k);
  }
  if (transport_->last_error() != 0) {
    ++stats_.bus.receive_errors;
    // A persistent error (interface down) would make poll() return at once
    // forever; this thread is not a worker, so it may pause.
    timespec pause{0, 1'000'000};
    nanosleep(&pause, nullptr);
  }
}

void CanBridge::handle(const ReceivedFrame& f, std::int64_t k) {
  const canid_t id = f.frame.can_id;
  if (id & CAN_ERR_FLAG) {
    ++stats_.bus.error_frames;
    stats_.bus.bus_off += (id & CAN_ERR_BUSOFF) != 0;
    return emit(CanEventKind::bus_error, k);
  }
  std::size_t r = 0;
  while (r < rx_.size() && rx_[r].frame->message->id != (id & CAN_EFF_MASK)) ++r;
  if (r == rx_.size() || (id & CAN_RTR_FLAG) ||
      static_cast<bool>(id & CAN_EFF_FLAG) != rx_[r].frame->message->extended) {
    ++stats_.bus.unexpected_frames;
    return;
  }
  RxState& state = rx_[r];
  state.arrived = true;  // answered (lock-step), whatever the faults and checks below make of it
  record(f.frame, k, false);  // as it came off the bus
  if (f.kernel_time_ns != 0) {
    if (state.last_arrival_ns != 0) state.stats->interval.record(f.kernel_time_ns - state.last_arrival_ns);
    state.last_arrival_ns = f.kernel_time_ns;
  }
  // The frame's own faults sit between the bus and the checks.
  std::array<std::uint8_t, 8> data{};
  std::memcpy(data.data(), f.frame.data, sizeof f.frame.data);
  std::uint8_t length = f.frame.len;
  int copies = 1;
  faults_->received_frame(r, k, data, length, copies);
  for (int c = 0; c < copies; ++c) check(r, data, length, k);
}

void CanBridge::check(std::size_t r, const std::array<std::uint8_t, 8>& data, std::uint8_t length, std::int64_t k) {
  RxState& state = rx_[r];
  const RxFrame& frame = *state.frame;
  const DecodedFrame d = decode_frame(*frame.message, data.data(), length, decoded_.data());
  switch (d.check) {
    case FrameCheck::wrong_length: return enter_failsafe(r, RxFault::wrong_length, k);
    case FrameCheck::bad_checksum: return enter_failsafe(r, RxFault::bad_checksum, k);
    case FrameCheck::out_of_range:
    case FrameCheck::ok: break;
  }
  const bool counter_ok = state.resync || d.counter == ((state.last_counter + 1) & 0x0F);
  state.last_counter = d.counter;
  state.resync = false;
  if (!counter_ok) return enter_failsafe(r, RxFault::counter_jump, k);
  if (d.check == FrameCheck::out_of_range) return enter_failsafe(r, RxFault::out_of_range, k);
  for (std::size_t i = 0; i < frame.signals.size(); ++i) {
    if (faults_->received_command(r, i, decoded_[i], k, true))
      system_.set_input(frame.signals[i].external, frame.signals[i].to_model(decoded_[i]));
  }
  state.last_valid_step = k;
  ++state.stats->accepted;
  if (state.failsafe) {
    state.failsafe = false;
    emit(CanEventKind::failsafe_left, k, static_cast<std::int32_t>(r));
  }
}

}  // namespace hilsim::can_bridge
