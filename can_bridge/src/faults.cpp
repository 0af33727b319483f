#include "hilsim/can_bridge/faults.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "hilsim/can_bridge/fault_list.hpp"

namespace hilsim::can_bridge {

namespace {

struct KindInfo {
  FaultKind kind;
  const char* name;
  bool signal, command, frame, input;  // which targets take it
};

constexpr KindInfo kKinds[] = {
    {FaultKind::stuck, "stuck", true, true, false, true},
    {FaultKind::offset, "offset", true, true, false, true},
    {FaultKind::gain, "gain", true, true, false, true},
    {FaultKind::drift, "drift", true, false, false, true},
    {FaultKind::noise, "noise", true, false, false, false},
    {FaultKind::out_of_range, "out_of_range", true, false, false, false},
    {FaultKind::lag, "lag", true, false, false, false},
    {FaultKind::drop, "drop", false, false, true, false},
    {FaultKind::delay, "delay", false, false, true, false},
    {FaultKind::bad_checksum, "bad_checksum", false, false, true, false},
    {FaultKind::frozen_counter, "frozen_counter", false, false, true, false},
    {FaultKind::skipping_counter, "skipping_counter", false, false, true, false},
    {FaultKind::wrong_length, "wrong_length", false, false, true, false},
    {FaultKind::duplicate, "duplicate", false, false, true, false},
};

bool takes(const KindInfo& k, FaultTarget t) {
  switch (t) {
    case FaultTarget::signal: return k.signal;
    case FaultTarget::command: return k.command;
    case FaultTarget::frame: return k.frame;
    case FaultTarget::input: return k.input;
  }
  return false;
}

// The most frames one delay fault holds back.
constexpr int kMaxDelayCycles = 64;

// splitmix64: a counter-based generator, so that a draw depends on (seed,
// step) alone, not on how many came before.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double unit_open(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }

// A standard normal draw (Box-Muller) for one step.
double normal(std::uint64_t seed, std::int64_t step) {
  const std::uint64_t a = mix(seed ^ mix(static_cast<std::uint64_t>(step)));
  const double u1 = unit_open(a), u2 = unit_open(mix(a));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::vector<std::string> signal_names(const Dbc& dbc, Direction d) {
  std::vector<std::string> out;
  for (const MessageCodec& m : dbc.messages)
    if (m.direction == d)
      for (const SignalInfo& s : m.signals) out.emplace_back(s.name);
  return out;
}

std::vector<std::string> frame_names(const Dbc& dbc) {
  std::vector<std::string> out;
  for (const MessageCodec& m : dbc.messages) out.emplace_back(m.name);
  return out;
}

// The message that carries signal `name` in direction `d`, or null.
const MessageCodec* carrier(const Dbc& dbc, const std::string& name, Direction d) {
  for (const MessageCodec& m : dbc.messages)
    if (m.direction == d)
      for (const SignalInfo& s : m.signals)
        if (s.name == name) return &m;
  return nullptr;
}

Fault read_one(config::Section& s, const Dbc& dbc, const std::vector<std::string>& inputs) {
  Fault f;
  f.where = s.where();
  int targets = 0;
  for (auto [key, target] : {std::pair{"signal", FaultTarget::signal}, std::pair{"frame", FaultTarget::frame},
                             std::pair{"command", FaultTarget::command}, std::pair{"input", FaultTarget::input}})
    if (s.has(key)) ++targets, f.target = target, f.name = s.string(key, std::nullopt);
  if (targets != 1)
    s.fail(nullptr, "expected exactly one of 'signal' (a value the simulator sends), 'frame' (a frame it sends or "
                    "receives), 'command' (a value it receives) or 'input' (a model input: cyl2.misfire)");
  const char* target_key = to_string(f.target);
  if (f.target == FaultTarget::input) {
    if (std::find(inputs.begin(), inputs.end(), f.name) == inputs.end())
      s.fail(target_key, "'" + f.name + "' is not an external input of the model" +
                             did_you_mean(f.name, inputs) +
                             " (the plant's fault inputs: cylN.misfire, cylN.injector_flow_fraction, "
                             "airpath.boost_leak_area)");
  } else if (f.target == FaultTarget::frame) {
    // Either way: the DBC says whether the simulator sends it or receives it.
    if (!dbc.find(f.name))
      s.fail(target_key, "'" + f.name + "' is not a frame of " + std::string(dbc.file_name) +
                             did_you_mean(f.name, frame_names(dbc)) + "; frames: " + config::join(frame_names(dbc)));
  } else {
    const Direction d = f.target == FaultTarget::signal ? Direction::transmit : Direction::receive;
    if (!carrier(dbc, f.name, d)) {
      std::string why = "'" + f.name + "' is not a signal the simulator " +
                        (d == Direction::transmit ? "sends" : "receives") + " in " + std::string(dbc.file_name);
      if (carrier(dbc, f.name, d == Direction::transmit ? Direction::receive : Direction::transmit))
        why += ": it is one it " + std::string(d == Direction::transmit ? "receives (use 'command:')" : "sends (use 'signal:')");
      else
        why += did_you_mean(f.name, signal_names(dbc, d));
      s.fail(target_key, why);
    }
  }
  std::vector<std::string> kinds;
  for (const KindInfo& k : kKinds)
    if (takes(k, f.target)) kinds.emplace_back(k.name);
  const std::string kind = s.choice("kind", std::nullopt, kinds);
  for (const KindInfo& k : kKinds)
    if (kind == k.name) f.kind = k.kind;

  f.at_s = s.number("at_s", std::nullopt, 0.0, 1e9);
  f.until_s = s.number("until_s", std::numeric_limits<double>::infinity(), 0.0, 1e9);
  if (s.has("until_s") && !(f.until_s > f.at_s))
    s.fail("until_s", "is " + config::exact(f.until_s) + " s, expected after at_s (" + config::exact(f.at_s) + " s)");
  constexpr double big = 1e12;
  switch (f.kind) {
    case FaultKind::stuck:
      f.has_value = s.has("value");
      if (f.has_value) f.value = s.number("value", std::nullopt, -big, big);
      break;
    case FaultKind::offset: f.offset = s.number("offset", std::nullopt, -big, big); break;
    case FaultKind::gain: f.gain = s.number("gain", std::nullopt, -big, big); break;
    case FaultKind::noise:
      f.sigma = s.number("sigma", std::nullopt, 0.0, big);
      f.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, std::numeric_limits<long>::max()));
      break;
    case FaultKind::drift: f.rate = s.number("rate", std::nullopt, -big, big); break;
    case FaultKind::lag: f.tau_s = s.number("tau_s", std::nullopt, 1e-6, 1e4); break;
    case FaultKind::delay: f.cycles = static_cast<int>(s.integer("cycles", std::nullopt, 1, kMaxDelayCycles)); break;
    case FaultKind::wrong_length: {
      const int own = dbc.find(f.name)->length;
      f.length = static_cast<int>(s.integer("length", own - 1, 0, 8));
      if (f.length == own) s.fail("length", "is the frame's own length (" + std::to_string(own) + ")");
      break;
    }
    default: break;
  }
  s.finish();
  return f;
}

std::string seconds(double t) {
  std::ostringstream o;
  o << t;
  return o.str();
}

}  // namespace

const char* to_string(FaultTarget target) {
  switch (target) {
    case FaultTarget::signal: return "signal";
    case FaultTarget::frame: return "frame";
    case FaultTarget::command: return "command";
    case FaultTarget::input: return "input";
  }
  return "?";
}

const char* to_string(FaultKind kind) {
  for (const KindInfo& k : kKinds)
    if (k.kind == kind) return k.name;
  return "?";
}

std::string Fault::describe() const {
  std::ostringstream o;
  o << name << " " << to_string(kind);
  switch (kind) {
    case FaultKind::stuck: o << (has_value ? " at " + seconds(value) : " at its last value"); break;
    case FaultKind::offset: o << " " << offset; break;
    case FaultKind::gain: o << " " << gain; break;
    case FaultKind::noise: o << " sigma " << sigma << " (seed " << seed << ")"; break;
    case FaultKind::drift: o << " " << rate << " per s"; break;
    case FaultKind::lag: o << " tau " << tau_s << " s"; break;
    case FaultKind::delay: o << " " << cycles << " cycles"; break;
    case FaultKind::wrong_length: o << " " << length << " bytes"; break;
    default: break;
  }
  o << " from " << at_s << " s" << (std::isinf(until_s) ? "" : " to " + seconds(until_s) + " s");
  return o.str();
}

std::vector<Fault> read_faults(const YAML::Node& list, const std::string& file, const std::string& path,
                               const Dbc& dbc, const std::vector<std::string>& inputs,
                               std::shared_ptr<const config::Origins> origins) {
  std::vector<Fault> out;
  if (!list.IsDefined() || list.IsNull()) return out;
  if (!list.IsSequence()) {
    const auto set = origins ? origins->find(path) : config::Origins::const_iterator{};
    throw config::ConfigError((origins && set != origins->end() ? set->second : config::location(file, list.Mark())) +
                              ": '" + path + "': expected a list of faults ({at_s: 5.0, signal: Lambda, kind: stuck, "
                              "value: 0.85})");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    config::Section s(list[i], file, path + "[" + std::to_string(i) + "]", origins);
    out.push_back(read_one(s, dbc, inputs));
  }
  return out;
}

double faulted_value(const Fault& f, double v, double t_s, double t0_s, double h_s, std::int64_t step, double held,
                     double& state) {
  switch (f.kind) {
    case FaultKind::stuck: return f.has_value ? f.value : held;
    case FaultKind::offset: return v + f.offset;
    case FaultKind::gain: return v * f.gain;
    case FaultKind::noise: return v + f.sigma * normal(f.seed, step);
    case FaultKind::drift: return v + f.rate * (t_s - t0_s);
    case FaultKind::lag:
      // Exact for a value held over the interval since the last call.
      state += (v - state) * (1.0 - std::exp(-h_s / f.tau_s));
      return state;
    default: return v;
  }
}

}  // namespace hilsim::can_bridge
