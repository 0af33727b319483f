#include "hilsim/can_bridge/can_plugin.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "hilsim/can_bridge/dbc.hpp"
#include "hilsim/can_bridge/fault_list.hpp"
#include "hilsim/config/run_config.hpp"

namespace hilsim::can_bridge {

namespace {

using nlohmann::json;

std::string hex_id(std::uint32_t id) {
  std::ostringstream s;
  s << "0x" << std::hex << std::uppercase << id;
  return s.str();
}

json bindings_json(const std::vector<SignalBinding>& signals, bool received) {
  json j = json::array();
  for (const auto& s : signals) {
    json one = {{"signal", s.signal}, {received ? "input" : "source", s.port}, {"unit", s.unit},
                {"scale", s.scale}, {"offset", s.offset}};
    if (received) one["failsafe"] = s.failsafe;
    j.push_back(one);
  }
  return j;
}

json can_json(const CanStats& c) {
  json tx = json::array(), rx = json::array();
  for (const auto& f : c.transmit)
    tx.push_back({{"frame", f.name}, {"signals", bindings_json(f.signals, false)}, {"id", hex_id(f.id)}, {"cycle_ms", f.cycle_ms}, {"sent", f.sent},
                  {"queue_full", f.queue_full}, {"failed", f.failed}, {"clamped", f.clamped},
                  {"interval", executive::to_json(f.interval)}, {"latency", executive::to_json(f.latency)}});
  for (const auto& f : c.receive)
    rx.push_back({{"frame", f.name}, {"signals", bindings_json(f.signals, true)}, {"id", hex_id(f.id)}, {"cycle_ms", f.cycle_ms}, {"timeout_s", f.timeout_s},
                  {"accepted", f.accepted}, {"timeouts", f.timeouts}, {"wrong_length", f.wrong_length},
                  {"bad_checksum", f.bad_checksum}, {"counter_jumps", f.counter_jumps},
                  {"out_of_range", f.out_of_range}, {"failsafe_entries", f.failsafe_entries},
                  {"first_failsafe_s", f.first_failsafe_s}, {"first_fault", to_string(f.first_fault)},
                  {"in_failsafe_at_end", f.in_failsafe_at_end}, {"interval", executive::to_json(f.interval)}});
  json faults = json::array();
  for (const auto& f : c.faults)
    faults.push_back({{"fault", f.description}, {"target", f.target}, {"kind", f.kind}, {"name", f.name},
                      {"at_s", f.at_s}, {"until_s", std::isinf(f.until_s) ? json(nullptr) : json(f.until_s)},
                      {"applied", f.applied}, {"first_s", f.first_s}, {"last_s", f.last_s}});
  return {{"interface", c.interface_name},
          {"bindings", c.bindings_file},
          {"transmit", tx},
          {"receive", rx},
          {"faults", faults},
          {"bus",
           {{"error_frames", c.bus.error_frames},
            {"bus_off", c.bus.bus_off},
            {"unexpected_frames", c.bus.unexpected_frames},
            {"kernel_drops", c.bus.kernel_drops},
            {"receive_errors", c.bus.receive_errors},
            {"ticks_dropped", c.bus.ticks_dropped}}},
          {"io_thread", executive::to_json(c.io_thread)}};
}

void print_can(std::ostream& out, const CanStats& c) {
  out << "CAN on " << c.interface_name << " (I/O thread "
      << (c.io_thread.core >= 0 ? "on CPU " + std::to_string(c.io_thread.core) + ", " : "") << c.io_thread.policy
      << (c.io_thread.priority ? " " + std::to_string(c.io_thread.priority) : "") << "):\n";
  out << "  " << std::left << std::setw(15) << "sent" << std::setw(7) << "id" << std::right << std::setw(7)
      << "cycle" << std::setw(9) << "frames" << std::setw(11) << "dropped" << std::setw(9) << "clamped"
      << std::setw(26) << "interval mean/max [ms]" << "\n";
  auto ms = [](double ns) { return ns / 1e6; };
  for (const auto& f : c.transmit) {
    std::ostringstream iv;
    iv << std::fixed << std::setprecision(2) << ms(f.interval.mean_ns()) << " / "
       << ms(static_cast<double>(f.interval.max_ns()));
    out << "  " << std::left << std::setw(15) << f.name << std::setw(7) << hex_id(f.id) << std::right
        << std::setw(5) << f.cycle_ms << "ms" << std::setw(9) << f.sent << std::setw(11) << (f.queue_full + f.failed)
        << std::setw(9) << f.clamped << std::setw(26) << iv.str() << "\n";
  }
  out << "  " << std::left << std::setw(15) << "received" << std::setw(7) << "id" << std::right << std::setw(7)
      << "cycle" << std::setw(9) << "valid" << std::setw(9) << "timeout" << std::setw(8) << "length" << std::setw(8)
      << "crc" << std::setw(9) << "counter" << std::setw(7) << "range" << std::setw(11) << "fail-safe" << "\n";
  for (const auto& f : c.receive) {
    out << "  " << std::left << std::setw(15) << f.name << std::setw(7) << hex_id(f.id) << std::right
        << std::setw(5) << f.cycle_ms << "ms" << std::setw(9) << f.accepted << std::setw(9) << f.timeouts
        << std::setw(8) << f.wrong_length << std::setw(8) << f.bad_checksum << std::setw(9) << f.counter_jumps
        << std::setw(7) << f.out_of_range << std::setw(11) << f.failsafe_entries;
    if (f.first_failsafe_s >= 0)
      out << "  first at t = " << std::setprecision(3) << f.first_failsafe_s << " s (" << to_string(f.first_fault)
          << ")" << (f.in_failsafe_at_end ? ", still in fail-safe at the end" : "");
    out << "\n";
  }
  out << "  bus: " << c.bus.error_frames << " error frames (" << c.bus.bus_off << " bus-off), "
      << c.bus.unexpected_frames << " unexpected frames, " << c.bus.kernel_drops << " dropped by the kernel, "
      << c.bus.ticks_dropped << " ticks dropped (I/O thread behind), " << c.bus.receive_errors << " receive errors\n";
  for (const auto& f : c.faults) {
    out << "  fault inserted: " << f.description << ": ";
    if (f.applied == 0) out << "never acted (the run ended first?)\n";
    else out << f.applied << " times, first at t = " << std::setprecision(3) << f.first_s << " s, last at " << f.last_s << " s\n";
  }
  for (const auto& warn : c.io_thread.warnings) out << "  warning: " << warn << "\n";
}

const config::KeyTable kCan{"can", {
    config::boolean("enabled", false, "run the CAN bridge"),
    config::text("interface", "vcan0", "SocketCAN interface name (`--can-interface`)"),
    config::path("bindings", std::nullopt, "the signal-to-port bindings (`configs/can/engine_bindings.yaml`)")
        .defaults_to("required when enabled"),
    config::integer("priority", 0, 0, 99, "SCHED_FIFO priority of the bridge's I/O thread (0: SCHED_OTHER)")
        .defaults_to("`executive.priority` - 1"),
    config::integer("cpu", -1, -1, 4095,
                    "CPU of the I/O thread; -1 leaves it unpinned (in lock-step: worker 0's CPU, else the one it "
                    "starts on, so that a tick's frames keep their order on vcan)"),
    config::integer("queue_ticks", 256, 2, 1 << 20,
                    "capacity of the ring between worker 0 and the I/O thread, in CAN ticks (a full ring drops "
                    "and counts)"),
    config::number("lockstep_timeout_s", 1.0, 1e-3, 3600.0,
                   "lock-step: how long (wall clock) a tick waits for the controller's command frames before the "
                   "run ends with exit 1"),
    config::other("faults", "list", "none",
                  "faults to insert at simulated times: `{at_s: 5, until_s: 6, signal: Lambda, kind: stuck, value: "
                  "0.85}` (docs/faults.md)"),
    config::path("faults_file", "", "a YAML file whose `faults:` list is inserted too (a scenario's)")
        .defaults_to("none"),
}};

}  // namespace

CanPlugin::CanPlugin(std::unique_ptr<CanBridge> bridge, executive::Mode mode, double lockstep_timeout_s)
    : bridge_(std::move(bridge)),
      catalog_(bridge_->event_catalog()),
      afap_(mode == executive::Mode::afap),
      lockstep_(mode == executive::Mode::lockstep),
      lockstep_timeout_s_(lockstep_timeout_s) {}

void CanPlugin::describe(std::ostream& out) const {
  const CanStats& c = bridge_->stats();
  out << "  CAN on " << c.interface_name << ": " << c.transmit.size() << " frames out, " << c.receive.size()
      << " command frames in (" << c.bindings_file << ")\n";
  for (const FaultStats& f : c.faults) out << "  fault to insert: " << f.description << "\n";
  if (afap_) out << "  note: as fast as possible, frames go out at simulation speed, not on their wall-clock cycle\n";
  if (lockstep_)
    out << "  lock-step: after each " << kTickFrame << " the run waits for the command frames due at that tick (at most "
        << lockstep_timeout_s_ << " s) and applies them from the next step\n";
}

void CanPlugin::start(const executive::PluginStart& s) { bridge_->start(s.exec, s.events, s.producer); }

void CanPlugin::stop(const executive::RunResult&) { bridge_->stop(); }

json CanPlugin::report() const { return can_json(bridge_->stats()); }

void CanPlugin::print_summary(std::ostream& out) const { print_can(out, bridge_->stats()); }

const config::KeyTable& CanSetup::keys() const { return kCan; }

void CanSetup::read(config::Section& s, const config::RunConfig& run) {
  settings_ = {};
  warnings_.clear();
  settings_.enabled = s.boolean("enabled");
  // With the bridge off, every other key of the section (--can-interface too) does nothing.
  if (!settings_.enabled && s.node().IsMap())
    for (const auto& kv : s.node()) {
      const std::string key = kv.first.as<std::string>();
      if (key != "enabled")
        warnings_.push_back(s.where(key.c_str()) + ": '" + s.key_path(key.c_str()) +
                            "' does nothing: the CAN bridge is off (can.enabled: false)");
    }
  settings_.interface_name = s.text("interface");
  settings_.bindings_file = s.input_file("bindings", settings_.enabled ? std::nullopt : std::optional<std::string>(""));
  settings_.bridge.lockstep = run.executive.mode == executive::Mode::lockstep;
  settings_.bridge.io_thread.core = static_cast<int>(s.integer("cpu"));
  if (const std::string why = executive::unusable_cpu_reason(settings_.bridge.io_thread.core); !why.empty())
    s.fail("cpu", why);
  // Lock-step: the I/O thread works only while the workers wait at the gate,
  // so worker 0's CPU is free for it (and it must send from one CPU: CanBridge::start).
  if (settings_.bridge.lockstep && settings_.bridge.io_thread.core < 0)
    settings_.bridge.io_thread.core = run.executive.workers.front().rt.core;
  settings_.bridge.io_thread.priority = static_cast<int>(s.integer("priority", std::max(run.priority - 1, 0)));
  settings_.bridge.queue_ticks = static_cast<std::size_t>(s.integer("queue_ticks"));
  settings_.bridge.lockstep_timeout_s = s.number("lockstep_timeout_s");
  std::vector<std::string> inputs;
  for (const models::ExternalInput& e : run.assembly.externals) inputs.push_back(e.name);
  settings_.bridge.faults =
      read_faults(s.raw("faults"), s.file(), s.key_path("faults"), compiled_dbc(), inputs, s.origins());
  if (const std::string file = s.input_file("faults_file"); !file.empty()) {
    const YAML::Node doc = config::load_yaml_file(file);
    if (!doc.IsMap() || !doc["faults"])
      s.fail("faults_file", file + " has no 'faults:' list");
    for (Fault& f : read_faults(doc["faults"], file, "faults", compiled_dbc(), inputs))
      settings_.bridge.faults.push_back(std::move(f));
  }
  // A fault is judged on what it did: one that starts after the run is refused, one that would outlast it is
  // said to end with it.
  for (const Fault& f : settings_.bridge.faults) {
    if (f.at_s >= run.duration_s)
      throw config::ConfigError(f.where + ": fault '" + f.describe() + "' starts at or after the run's end (" +
                                config::exact(run.duration_s) + " s): it would never act");
    if (std::isfinite(f.until_s) && f.until_s > run.duration_s)
      warnings_.push_back(f.where + ": fault '" + f.describe() + "' ends with the run at " +
                          config::exact(run.duration_s) + " s, not at its until_s");
  }
  if (settings_.bridge.lockstep && !settings_.enabled)
    s.fail("enabled", "run.mode lockstep waits at each CAN tick for a controller's command frames: it needs the CAN "
                      "bridge (can.enabled: true); a run without a controller is --mode afap");
}

namespace {

// The bridge times its frames on the run's clock: on worker 0's path a read is then no system call.
CanBridgeSettings with_clock(CanBridgeSettings settings, executive::Clock* clock) {
  if (clock) settings.clock = clock;
  return settings;
}

}  // namespace

std::unique_ptr<executive::RunPlugin> CanSetup::build(const config::BuildContext& c) const {
  if (!settings_.enabled) return nullptr;
  Bindings bindings = load_bindings(settings_.bindings_file, compiled_dbc(), c.system);
  try {
    auto socket = std::make_unique<CanSocket>(CanSocket::open(settings_.interface_name, bindings.receive_ids()));
    return std::make_unique<CanPlugin>(
        std::make_unique<CanBridge>(std::move(socket), std::move(bindings), c.system, with_clock(settings_.bridge, c.clock)),
        c.run.executive.mode, settings_.bridge.lockstep_timeout_s);
  } catch (const CanError& e) {
    throw CanError("CAN is enabled (can.enabled in " + c.run.file + ") but " + e.what());
  }
}

std::unique_ptr<config::PluginSetup> plugin_setup() { return std::make_unique<CanSetup>(); }

}  // namespace hilsim::can_bridge
