#include "hilsim/can_bridge/fault_injector.hpp"

#include <cmath>

#include "hilsim/can_bridge/can_bridge.hpp"
#include "hilsim/models/number_text.hpp"

namespace hilsim::can_bridge {

FaultInjector::FaultInjector(const std::vector<Fault>& faults, const Bindings& bindings,
                             executive::CoupledSystem& system, double h_s, bool lockstep,
                             std::vector<FaultStats>& stats)
    : bindings_(bindings), system_(system), h_s_(h_s) {
  for (const TxFrame& t : bindings_.transmit) last_sent_.emplace_back(t.signals.size(), 0.0);
  for (const RxFrame& r : bindings_.receive) last_received_.emplace_back(r.signals.size(), std::nan(""));
  stats.clear();
  stats.reserve(faults.size());
  for (const Fault& f : faults) {
    State s{&f, nullptr, std::llround(f.at_s / h_s_), std::isinf(f.until_s) ? INT64_MAX : std::llround(f.until_s / h_s_)};
    auto unbound = [&](const std::string& what) {
      throw FaultError(f.where + ": fault on " + f.name + ": " + what + " in " + bindings_.file);
    };
    if (f.target == FaultTarget::input) {
      const auto& ext = system_.externals();
      while (s.input < ext.size() && ext[s.input].name != f.name) ++s.input;
      if (s.input == ext.size()) throw FaultError(f.where + ": fault on " + f.name + ": not an external input");
      for (const RxFrame& r : bindings_.receive)
        for (std::size_t i = 0; i < r.signals.size(); ++i)
          if (r.signals[i].external == s.input) {
            const std::string command(r.message->signals[i].name);
            unbound("it is driven by the command " + command + " (use 'command: " + command + "')");
          }
      s.held = system_.input_value(s.input);  // the run's value: what the faults act on
    } else if (f.target == FaultTarget::command) {
      bool found = false;
      for (std::size_t r = 0; r < bindings_.receive.size() && !found; ++r)
        for (std::size_t i = 0; i < bindings_.receive[r].message->signals.size() && !found; ++i)
          if (bindings_.receive[r].message->signals[i].name == f.name) s.frame = r, s.signal = i, found = true;
      if (!found) unbound("its frame is not received (not under 'receive:')");
    } else if (f.target == FaultTarget::frame) {
      bool found = false;
      for (std::size_t t = 0; t < bindings_.transmit.size() && !found; ++t)
        if (bindings_.transmit[t].message->name == f.name) s.frame = t, found = true;
      for (std::size_t r = 0; r < bindings_.receive.size() && !found; ++r)
        if (bindings_.receive[r].message->name == f.name) s.frame = r, s.received = found = true;
      if (!found) unbound("it is neither sent nor received (under neither 'transmit:' nor 'receive:')");
      if (lockstep && f.name == kTickFrame)
        throw FaultError(f.where + ": fault on " + f.name + ": in lock-step it is the bench's handshake, "
                         "not the engine's I/O: a broken one stops the run, it tests no ECU reaction");
      if (f.kind == FaultKind::delay) s.payloads.resize(static_cast<std::size_t>(f.cycles) + 1);
    } else {
      bool found = false;
      for (std::size_t t = 0; t < bindings_.transmit.size() && !found; ++t) {
        const MessageCodec& m = *bindings_.transmit[t].message;
        for (std::size_t i = 0; i < m.signals.size() && !found; ++i)
          if (m.signals[i].name == f.name) s.frame = t, s.signal = i, found = true;
      }
      if (!found) unbound("its frame is not sent (not under 'transmit:')");
      if (f.kind == FaultKind::out_of_range) {
        const SignalInfo& info = bindings_.transmit[s.frame].message->signals[s.signal];
        if (!(info.raw_limit > info.maximum))
          unbound("its bits hold no raw value past its DBC range (" + exact(info.maximum) + ")");
      }
    }
    stats.push_back({f.describe(), to_string(f.target), to_string(f.kind), f.name, f.at_s, f.until_s});
    faults_.push_back(std::move(s));
  }
  for (std::size_t i = 0; i < faults_.size(); ++i) faults_[i].stats = &stats[i];
}

void FaultInjector::at_tick(std::int64_t k, FaultListener& listener) {
  bool any = false, inputs_moved = false;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    State& s = faults_[i];
    const bool now = k >= s.from_step && k < s.until_step;
    any |= now;
    if (now == s.active) continue;
    s.active = now;
    inputs_moved |= s.fault->target == FaultTarget::input;
    if (!now) {
      listener.fault_changed(i, false, k);
      continue;
    }
    const Fault& f = *s.fault;
    if (f.target == FaultTarget::signal) s.held = s.lag = last_sent_[s.frame][s.signal];
    if (f.target == FaultTarget::command) {
      s.held = last_received_[s.frame][s.signal];
      // An actuator stuck at a value goes there now, whatever comes.
      if (f.kind == FaultKind::stuck && f.has_value) {
        const RxSignal& sig = bindings_.receive[s.frame].signals[s.signal];
        system_.set_input(sig.external, sig.to_model(f.value));
        count(s, k);
      }
    }
    listener.fault_changed(i, true, k);
  }
  any_active_ = any;
  // A model input: the run's value through its active faults in list
  // order, set at every tick one is active (a drift moves) and once more
  // when the last ends.
  const double t = static_cast<double>(k) * h_s_;
  for (State& s : faults_) {
    if (s.fault->target != FaultTarget::input || !(s.active || inputs_moved)) continue;
    if (s.active) count(s, k);
    double v = s.held;
    for (State& o : faults_)
      if (o.fault->target == FaultTarget::input && o.input == s.input && o.active)
        v = faulted_value(*o.fault, v, t, static_cast<double>(o.from_step) * h_s_, h_s_, k, o.held, o.lag);
    system_.set_input(s.input, v);
  }
}

double FaultInjector::transmitted_value(std::size_t f, std::size_t i, double dbc, std::int64_t k, bool& beyond) {
  last_sent_[f][i] = dbc;
  const TxFrame& frame = bindings_.transmit[f];
  for (State& s : faults_) {
    if (!s.active || s.fault->target != FaultTarget::signal || s.frame != f || s.signal != i) continue;
    count(s, k);
    if (s.fault->kind == FaultKind::out_of_range) {
      beyond = true;
      dbc = frame.message->signals[i].raw_limit;
      continue;
    }
    const double cycle_s = static_cast<double>(frame.period_steps) * h_s_;
    dbc = faulted_value(*s.fault, dbc, static_cast<double>(k) * h_s_, static_cast<double>(s.from_step) * h_s_, cycle_s,
                        k, s.held, s.lag);
  }
  return dbc;
}

int FaultInjector::counter_step(std::size_t f) const {
  int step = 1;
  for (const State& s : faults_)
    if (s.active && s.fault->target == FaultTarget::frame && !s.received && s.frame == f) {
      if (s.fault->kind == FaultKind::frozen_counter) step = 0;
      if (s.fault->kind == FaultKind::skipping_counter) step = 2;
    }
  return step;
}

void FaultInjector::transmitted_frame(std::size_t f, std::int64_t k, std::array<std::uint8_t, 8>& data,
                                      std::uint8_t& length, int& copies) {
  for (State& s : faults_)
    if (s.fault->target == FaultTarget::frame && !s.received && s.frame == f)
      break_frame(s, s.active, k, data, length, copies);
}

void FaultInjector::received_frame(std::size_t r, std::int64_t k, std::array<std::uint8_t, 8>& data,
                                   std::uint8_t& length, int& copies) {
  const MessageCodec& m = *bindings_.receive[r].message;
  for (State& s : faults_) {
    if (s.fault->target != FaultTarget::frame || !s.received || s.frame != r) continue;
    const bool active = k >= s.from_step && k < s.until_step;
    const FaultKind kind = s.fault->kind;
    if (kind != FaultKind::frozen_counter && kind != FaultKind::skipping_counter) {
      break_frame(s, active, k, data, length, copies);
      continue;
    }
    // The ECU's counter, rewritten: a frame too short to hold one fails its length check anyway.
    if (length != m.length) continue;
    const std::uint8_t counter = m.counter(data.data());
    if (!active) {
      s.counter = counter;
      s.frames = 0;
      continue;
    }
    count(s, k);
    if (kind == FaultKind::frozen_counter) {
      if (s.counter < 0) s.counter = counter;  // none before it: the first one in it repeats
      set_frame_counter(m, data, static_cast<std::uint8_t>(s.counter));
    } else {
      set_frame_counter(m, data, static_cast<std::uint8_t>((counter + ++s.frames) & 0x0F));
    }
  }
}

void FaultInjector::break_frame(State& s, bool active, std::int64_t k, std::array<std::uint8_t, 8>& data,
                                std::uint8_t& length, int& copies) {
  if (s.fault->kind == FaultKind::delay) {
    // Every payload goes into the ring, so that the fault has them from its start.
    const std::size_t n = s.payloads.size();
    s.payloads[s.frames % n] = {data, length};
    ++s.frames;
    if (!active) return;
    if (s.frames < n) {
      copies = 0;  // nothing that old yet
    } else {
      const Payload& oldest = s.payloads[s.frames % n];  // `cycles` frames ago
      data = oldest.data;
      length = oldest.length;
    }
    count(s, k);
    return;
  }
  if (!active) return;
  count(s, k);
  switch (s.fault->kind) {
    case FaultKind::drop: copies = 0; break;
    case FaultKind::bad_checksum: data[7] = static_cast<std::uint8_t>(~data[7]); break;
    case FaultKind::wrong_length: length = static_cast<std::uint8_t>(s.fault->length); break;
    case FaultKind::duplicate: copies = 2; break;
    default: break;  // a transmitted frame's counter: counter_step
  }
}

bool FaultInjector::received_command(std::size_t r, std::size_t i, double& dbc, std::int64_t k, bool valid) {
  if (valid) last_received_[r][i] = dbc;
  for (State& s : faults_) {
    if (!s.active || s.fault->target != FaultTarget::command || s.frame != r || s.signal != i) continue;
    count(s, k);
    if (s.fault->kind == FaultKind::stuck) {
      if (s.fault->has_value) dbc = s.fault->value;
      else if (std::isnan(s.held)) return false;  // no command yet: it stays where the run started it
      else dbc = s.held;
      continue;
    }
    double unused = 0.0;
    dbc = faulted_value(*s.fault, dbc, 0.0, 0.0, h_s_, k, s.held, unused);
  }
  return true;
}

void FaultInjector::count(State& s, std::int64_t k) {
  const double t = static_cast<double>(k) * h_s_;
  ++s.stats->applied;
  if (s.stats->first_s < 0) s.stats->first_s = t;
  s.stats->last_s = t;
}

}  // namespace hilsim::can_bridge
