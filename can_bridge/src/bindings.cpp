#include "hilsim/can_bridge/bindings.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <tuple>

#include "hilsim/config/yaml_schema.hpp"

namespace hilsim::can_bridge {

namespace {

using config::ConfigError;
using config::Section;

// Each unit as (quantity, SI value = value * factor + offset).
struct UnitDef {
  const char* quantity;
  double factor, offset;
};
const std::map<std::string, UnitDef>& units() {
  static const std::map<std::string, UnitDef> table{
      {"Pa", {"pressure", 1.0, 0.0}},     {"hPa", {"pressure", 1e2, 0.0}},
      {"kPa", {"pressure", 1e3, 0.0}},    {"bar", {"pressure", 1e5, 0.0}},
      {"K", {"temperature", 1.0, 0.0}},   {"degC", {"temperature", 1.0, 273.15}},
      {"kg/s", {"mass flow", 1.0, 0.0}},  {"g/s", {"mass flow", 1e-3, 0.0}},
      {"kg/h", {"mass flow", 1.0 / 3600.0, 0.0}},
      {"kg", {"mass", 1.0, 0.0}},         {"g", {"mass", 1e-3, 0.0}},
      {"mg", {"mass", 1e-6, 0.0}},
      {"1", {"ratio", 1.0, 0.0}},         {"", {"ratio", 1.0, 0.0}},
      {"%", {"ratio", 1e-2, 0.0}},
  };
  return table;
}

std::string quote(std::string_view s) { return "'" + std::string(s) + "'"; }

// "sensors.map" (any partition) or "airpath/sensors.map".
TxSource find_output(const std::string& ref, const executive::CoupledSystem& system, Section& where,
                     const char* key, std::string& unit) {
  // The bridge's own status values.
  for (auto [name, kind, u] : {std::tuple{"bridge.sim_time", TxSource::sim_time, "s"},
                               std::tuple{"bridge.overruns", TxSource::overruns, ""},
                               std::tuple{"bridge.failsafe_active", TxSource::failsafe_active, ""},
                               std::tuple{"bridge.fault_active", TxSource::fault_active, ""}})
    if (ref == name) {
      unit = u;
      return TxSource{kind, 0, 0, {}, ref};
    }
  const auto slash = ref.find('/');
  const std::string partition = slash == std::string::npos ? "" : ref.substr(0, slash);
  const std::string port = slash == std::string::npos ? ref : ref.substr(slash + 1);
  std::vector<std::string> all;
  std::vector<TxSource> found;
  for (std::size_t i = 0; i < system.num_partitions(); ++i) {
    const auto outputs = system.partition_system(i).outputs();
    for (std::size_t j = 0; j < outputs.size(); ++j) {
      all.push_back(outputs[j].name);
      if (outputs[j].name == port && (partition.empty() || partition == system.partition_name(i))) {
        found.push_back({TxSource::port, i, j, {}, system.partition_name(i) + "/" + port});
        unit = outputs[j].unit;
      }
    }
  }
  if (found.empty())
    where.fail(key, "no model output " + quote(ref) + did_you_mean(port, all) +
                        "; expected an output port ('sensors.map', 'airpath/sensors.map') or bridge.sim_time, "
                        "bridge.overruns, bridge.failsafe_active, bridge.fault_active");
  if (found.size() > 1) where.fail(key, "output " + quote(port) + " is in several partitions; write 'partition/" + port + "'");
  return found.front();
}

Conversion convert_or_fail(const std::string& from, const std::string& to, Section& where, const char* key) {
  try {
    return unit_conversion(from, to);
  } catch (const std::invalid_argument& e) {
    where.fail(key, e.what());
  }
}

// The DBC frames named in `section` (a map of frame name -> settings), each
// checked for existence and direction.
template <class Read>
void for_each_frame(Section& parent, const char* key, const Dbc& dbc, Direction direction, Read read) {
  YAML::Node frames = parent.raw(key);
  if (!frames.IsDefined() || frames.IsNull()) return;
  if (!frames.IsMap()) parent.fail(key, "expected a map of DBC frame names");
  std::vector<std::string> names;
  for (const MessageCodec& m : dbc.messages)
    if (m.direction == direction) names.emplace_back(m.name);
  for (const auto& kv : frames) {
    const std::string name = kv.first.as<std::string>();
    const std::string path = parent.key_path(key) + "." + name;
    const MessageCodec* m = dbc.find(name);
    if (!m || m->direction != direction)
      throw ConfigError(config::location(parent.file(), kv.first.Mark()) + ": " + quote(path) + ": " +
                        (m ? "frame " + quote(name) + " is sent by the " +
                                 (direction == Direction::transmit ? "ECU" : "simulator") + " in " + std::string(dbc.file_name)
                           : "no frame " + quote(name) + " in " + std::string(dbc.file_name) + did_you_mean(name, names)) +
                        "; expected one of: " + config::join(names));
    Section frame(kv.second, parent.file(), path);
    read(*m, frame);
    frame.finish();
  }
}

}  // namespace

Conversion unit_conversion(const std::string& from, const std::string& to) {
  if (from == to) return {};
  const auto f = units().find(from), t = units().find(to);
  if (f == units().end() || t == units().end() || std::string(f->second.quantity) != t->second.quantity)
    throw std::invalid_argument("cannot convert " + quote(from) + " to " + quote(to) +
                                " (expected the same unit, or two units of one quantity: Pa/hPa/kPa/bar, "
                                "K/degC, kg/s/g/s/kg/h, kg/g/mg, 1/%)");
  // SI = v * f + o_f;  to = (SI - o_t) / f_t
  return {f->second.factor / t->second.factor, (f->second.offset - t->second.offset) / t->second.factor};
}

std::vector<std::uint32_t> Bindings::receive_ids() const {
  std::vector<std::uint32_t> ids;
  for (const RxFrame& f : receive) ids.push_back(f.message->id);
  return ids;
}

Bindings load_bindings(const std::string& path, const Dbc& dbc, const executive::CoupledSystem& system) {
  Bindings b;
  b.file = path;
  Section top(config::load_yaml_file(path), path, "");

  // The DBC the file binds must be the one this binary was generated from.
  const std::string dbc_ref = top.string("dbc", std::nullopt);
  const std::filesystem::path dbc_path = std::filesystem::path(path).parent_path() / dbc_ref;
  std::uint64_t hash = 0;
  try {
    hash = fnv1a64_of_file(dbc_path.string());
  } catch (const std::runtime_error& e) {
    top.fail("dbc", e.what());
  }
  if (dbc_path.filename() != dbc.file_name || hash != dbc.fnv1a64)
    top.fail("dbc", quote(dbc_path.string()) + " is not the DBC this binary was built from (" +
                        std::string(dbc.file_name) + (dbc_path.filename() == dbc.file_name ? ", since changed" : "") +
                        "); rebuild (cmake --build build) after editing the DBC");

  const double h_s = system.communication_step_s();
  for_each_frame(top, "transmit", dbc, Direction::transmit, [&](const MessageCodec& m, Section& frame) {
    TxFrame tx{&m, 0, {}};
    const double steps = m.cycle_ms * 1e-3 / h_s;
    tx.period_steps = std::llround(steps);
    if (tx.period_steps < 1 || std::abs(steps - static_cast<double>(tx.period_steps)) > 1e-6 * steps)
      frame.fail(nullptr, "its cycle time, " + std::to_string(m.cycle_ms) +
                              " ms, is not a whole number of communication steps (" + std::to_string(h_s * 1e6) + " us)");
    for (const SignalInfo& s : m.signals) {
      const std::string name(s.name);
      if (!frame.has(name.c_str())) frame.fail(nullptr, "signal " + quote(name) + " has no source; expected '" + name + ": <output port>'");
      std::string unit;
      TxSource src = find_output(frame.string(name.c_str(), std::nullopt), system, frame, name.c_str(), unit);
      src.to_dbc = convert_or_fail(unit, std::string(s.unit), frame, name.c_str());
      tx.signals.push_back(src);
    }
    b.transmit.push_back(std::move(tx));
  });

  std::vector<std::string> inputs;
  for (const auto& e : system.externals()) inputs.push_back(e.name);
  for_each_frame(top, "receive", dbc, Direction::receive, [&](const MessageCodec& m, Section& frame) {
    RxFrame rx{&m, 0.0, {}};
    rx.timeout_s = frame.number("timeout_ms", 5.0 * m.cycle_ms, std::max(1.0, h_s * 1e3), 60'000.0) * 1e-3;
    Section signals = frame.section("signals");
    for (const SignalInfo& s : m.signals) {
      const std::string name(s.name);
      if (!signals.has(name.c_str()))
        signals.fail(nullptr, "signal " + quote(name) + " is not bound; expected '" + name +
                                  ": {input: <external input>, failsafe: <value in " + std::string(s.unit) + ">}'");
      Section sig = signals.section(name.c_str());
      const std::string input = sig.string("input", std::nullopt);
      std::size_t e = 0;
      while (e < inputs.size() && inputs[e] != input) ++e;
      if (e == inputs.size()) sig.fail("input", "no external input " + quote(input) + did_you_mean(input, inputs));
      RxSignal r{e, convert_or_fail(std::string(s.unit), system.externals()[e].unit, sig, "input"), 0.0, false};
      if (sig.has("failsafe") && sig.node()["failsafe"].IsScalar() && sig.node()["failsafe"].Scalar() == "hold")
        r.hold = sig.string("failsafe", std::nullopt) == "hold";
      else
        r.failsafe_dbc = sig.number("failsafe", std::nullopt, s.minimum, s.maximum);
      for (const RxFrame& other : b.receive)
        for (const RxSignal& o : other.signals)
          if (o.external == e) sig.fail("input", quote(input) + " is already driven by frame " + quote(other.message->name));
      for (const RxSignal& o : rx.signals)
        if (o.external == e) sig.fail("input", quote(input) + " is already driven by another signal of this frame");
      rx.signals.push_back(r);
      sig.finish();
    }
    signals.finish();
    b.receive.push_back(std::move(rx));
  });
  top.finish();
  return b;
}

}  // namespace hilsim::can_bridge
