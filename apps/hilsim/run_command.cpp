#include "run_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "hilsim/executive/environment_error.hpp"
#include "hilsim/executive/state_file.hpp"
#include "hilsim/host/host_check.hpp"
#include "hilsim/report/run_folder.hpp"
#include "hilsim/report/run_report.hpp"
#include "plugins.hpp"

#ifndef HILSIM_VERSION
#define HILSIM_VERSION "unknown"
#endif

namespace hilsim::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

// What build() makes of the settings: the run's folder (locked), the
// coupled system, its plugins and the executive over them.
struct BuiltRun {
  std::unique_ptr<report::RunFolder> folder;
  std::vector<std::string> cleared;  // the earlier run's files, removed
  std::unique_ptr<executive::Clock> clock;  // the executive's; outlives it
  std::unique_ptr<executive::CoupledSystem> system;
  executive::RunPlugins plugins;
  std::unique_ptr<executive::Executive> exec;
  std::vector<host::Finding> host;  // the worker CPUs as the run found them
};

// run.initial_state: the run goes on from a saved one, which must be of the
// same model, layout and coupling; at another communication step it is a
// warm start (said on stdout), not the saved run's exact continuation.
void restore_state(const config::RunConfig& cfg, executive::CoupledSystem& system) {
  if (cfg.initial_state.empty()) return;
  const std::string key = cfg.initial_state_where + ": 'run.initial_state': ";
  executive::RunState saved;
  try {
    saved = executive::read_state(cfg.initial_state);
  } catch (const executive::StateFileError& e) {
    throw config::ConfigError(key + e.what());
  }
  auto fail = [&](const std::string& what) { throw config::ConfigError(key + cfg.initial_state + " " + what); };
  if (saved.model != cfg.model_name) fail("was saved from model '" + saved.model + "', this run's is '" + cfg.model_name + "'");
  if (saved.layout != cfg.layout) fail("was saved from the " + saved.layout + " layout, this run is " + cfg.layout);
  if (saved.coupling != executive::to_string(cfg.coupling))
    fail("was saved under " + saved.coupling + " coupling, this run is " + executive::to_string(cfg.coupling));
  try {
    system.restore(saved.partitions, saved.steps, saved.communication_step_s);
  } catch (const std::invalid_argument& e) {
    fail(std::string("does not fit this run: ") + e.what());
  }
  if (saved.communication_step_s != cfg.communication_step_s)
    std::printf("Warm start from %s: saved at a %g us communication step, this run's is %g us (not an exact continuation)\n",
                cfg.initial_state.c_str(), saved.communication_step_s * 1e6, cfg.communication_step_s * 1e6);
}

BuiltRun build(const config::RunConfig& cfg, const std::vector<std::unique_ptr<config::PluginSetup>>& setups) {
  BuiltRun b;
  // First: a clock this machine cannot keep is refused before the earlier run's files go.
  b.clock = executive::make_clock(cfg.clock);
  b.folder = std::make_unique<report::RunFolder>(cfg.output_dir);
  b.system = std::make_unique<executive::CoupledSystem>(cfg.assembly, cfg.partitions, cfg.coupling,
                                                         cfg.communication_step_s, cfg.inputs, cfg.input_hold);
  restore_state(cfg, *b.system);
  bool cleared = false;
  for (const auto& setup : setups) {
    // Once the plugins that write nothing are set up (bindings read, bus
    // open), the earlier run's files go, before one creates its own.
    if (setup->writes_at_build() && !cleared) b.cleared = b.folder->clear(), cleared = true;
    if (!setup->writes_at_build() && cleared)
      throw std::logic_error("plugins.cpp: '" + setup->keys().section + "' writes nothing at build but comes after one that does");
    b.plugins.add(setup->build({cfg, *b.system, b.plugins.catalogs(), b.clock.get()}));
  }
  if (!cleared) b.cleared = b.folder->clear();

  executive::ExecutiveSettings settings = cfg.executive;
  settings.clock = b.clock.get();
  settings.probes = b.plugins.probes();
  settings.gate = b.plugins.gate();
  if (settings.mode == executive::Mode::lockstep && !settings.gate)  // the CAN setup refuses that when it reads
    throw std::logic_error("a lock-step run without a gate");
  b.exec = std::make_unique<executive::Executive>(*b.system, settings, b.plugins.observers());
  if (cfg.executive.mode == executive::Mode::realtime) {
    std::vector<int> cpus;
    for (const auto& w : cfg.executive.workers) {
      if (w.rt.core < 0) {
        cpus.clear();
        break;
      }
      cpus.push_back(w.rt.core);
    }
    std::sort(cpus.begin(), cpus.end());
    try {
      b.host = host::check_host(cpus);
    } catch (const std::exception& e) {
      // The check informs the report; it must never stop a run.
      b.host.push_back({"host check", host::Status::warn, std::string("could not run: ") + e.what(), ""});
    }
  }
  return b;
}

void print_header(std::ostream& out, const config::RunConfig& cfg, const BuiltRun& b) {
  std::size_t states = 0, indicators = 0;
  for (std::size_t i = 0; i < b.system->num_partitions(); ++i) {
    states += b.system->partition_system(i).num_states();
    indicators += b.system->partition_system(i).num_event_indicators();
  }
  const bool realtime = cfg.executive.mode == executive::Mode::realtime;
  out << "hilsim " << HILSIM_VERSION << ": " << cfg.file << "\n"
      << "  model " << cfg.model_name << " (" << cfg.layout << "): " << states << " states, " << indicators
      << " event indicators, " << b.system->num_partitions() << " partition(s), coupling "
      << executive::to_string(cfg.coupling)
      << (cfg.input_hold == executive::InputHold::first ? " (first-order hold)" : "") << ", communication step "
      << cfg.communication_step_s * 1e6 << " us\n"
      << "  mode "
      << (realtime ? "realtime"
          : cfg.executive.mode == executive::Mode::lockstep ? "lock-step (as fast as the controller answers)"
                                                             : "as fast as possible");
  if (realtime) out << " x" << cfg.executive.realtime_factor << ", pacing " << executive::to_string(cfg.executive.pacing);
  out << ", " << cfg.duration_s << " s simulated\n";
  for (const auto& warn : cfg.warnings) out << "  warning: " << warn << "\n";
  for (const auto& warn : b.exec->warnings()) out << "  warning: " << warn << "\n";
  for (const auto& p : b.plugins.all()) p->describe(out);
  if (!b.cleared.empty())
    out << "  cleared the earlier run's " << config::join(b.cleared) << " in " << cfg.output_dir
        << " (a run owns its folder: give each run its own --out to keep them)\n";
  out << std::flush;
}

// --save-state FILE (relative to the working folder): its folder made and
// found writable before the run, not after it.
void prepare_save_state(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw config::ConfigError("--save-state " + file + ": is a folder; expected a file to write, e.g. " +
                              (fs::path(file) / "state.json").string());
  // Made and checked as every output folder is (RunFolder's).
  report::create_output_folder(fs::absolute(file).parent_path().string(), "give --save-state " + file + " another place");
}

}  // namespace

int run_config(const std::string& config_path, const config::Overrides& overrides, const std::string& save_state,
               bool check_only) {
  const auto setups = plugin_setups();
  const config::RunConfig cfg = config::load_run_config(config_path, overrides, pointers(setups));
  if (check_only) {
    for (const std::string& w : cfg.warnings) std::cout << "warning: " << w << "\n";
    std::cout << "configuration OK: " << cfg.file << (cfg.warnings.empty() ? "" : " (with the warnings above)") << "\n";
    return 0;
  }
  if (!save_state.empty()) prepare_save_state(save_state);
  BuiltRun b = build(cfg, setups);
  print_header(std::cout, cfg, b);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // The live status line goes to a terminal only; logs stay clean.
  const bool tty = isatty(STDERR_FILENO);
  b.plugins.start(*b.exec, {HILSIM_VERSION, cfg.file, cfg.model_name, cfg.layout,
                            executive::to_string(cfg.executive.mode), cfg.executive.realtime_factor, cfg.steps()});
  executive::RunResult result = b.exec->run(g_stop, [tty](const executive::Progress& p) {
    if (!tty) return;
    std::fprintf(stderr, "\r  t = %8.3f s  real-time factor %5.3f  overruns %llu ", p.sim_time_s,
                 p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0, static_cast<unsigned long long>(p.overruns));
  });
  if (tty) std::fprintf(stderr, "\n");
  b.plugins.stop(result);

  report::RunRecord record{cfg, *b.system, result, executive::read_machine_context(), b.host, b.plugins};
  report::print_summary(std::cout, record);
  std::vector<std::string> written{cfg.output_dir + "/report.json"};
  report::write_json(written.back(), report::to_json(record));
  for (const auto& p : b.plugins.all())
    for (auto& f : p->write_files(cfg.output_dir)) written.push_back(std::move(f));
  written.push_back(cfg.output_dir + "/step_timing.csv");
  report::write_step_timing_csv(written.back(), result);
  if (!save_state.empty()) {
    // Only a run that ended with its outputs at its end time can be handed on.
    if (result.outputs_step != result.steps_done)
      std::cout << "State not saved to " << save_state << ": the run ended early\n";
    else {
      executive::write_state(save_state, {cfg.model_name, cfg.layout, executive::to_string(cfg.coupling),
                                          cfg.communication_step_s, result.steps_done + b.system->first_step(),
                                          b.system->state_after(result.steps_done)});
      written.push_back(save_state);
    }
  }
  std::cout << "Report: " << config::join(written) << "\n";
  // A model that ends the run itself (FMI terminateSimulation) completed it.
  const bool clean = result.end == executive::RunResult::End::completed || result.end == executive::RunResult::End::terminated;
  return clean ? 0 : 1;
}

// hilsim run CONFIG: its options become Overrides, each named as the user
// gave it, so that an error about the value names the option.
const Registration run_command{{1, "run", "run a configuration and write its report", [](CLI::App& cli) -> Action {
  struct Options {
    std::string config, mode, out, can_interface, save_state;
    std::vector<std::string> settings;
    double duration = 0, realtime_factor = 0;
    bool check = false;
  };
  auto o = std::make_shared<Options>();
  cli.add_option("CONFIG", o->config, "run configuration (YAML)")->required();
  cli.add_option("--duration", o->duration, "simulated seconds (overrides run.duration_s)")->check(seconds());
  cli.add_option("--save-state", o->save_state,
                 "write the run's state at its end to FILE, to go on from there (run.initial_state: FILE)");
  const config::Key& mode = config::core_key("run", "mode");
  cli.add_option("--mode", o->mode, config::join(mode.options) + " (overrides run.mode)")->check(CLI::IsMember(mode.options));
  cli.add_option("--out", o->out, "output folder (overrides run.output_dir)");
  const config::Key& factor = config::core_key("run", "realtime_factor");
  cli.add_option("--realtime-factor", o->realtime_factor,
                 "simulated s per wall s, e.g. 0.1 in a guest (overrides run.realtime_factor)")
      ->check(CLI::Range(factor.min, factor.max));
  cli.add_option("--can-interface", o->can_interface, "CAN interface (overrides can.interface)");
  cli.add_option("--set", o->settings, "KEY=VALUE: any configuration key, dotted (executive.coupling=strict)");
  cli.add_flag("--check", o->check, "read and check the configuration (its keys, parameters, bindings and faults), then exit");
  return [o, &cli] {
    config::Overrides overrides;
    if (cli.count("--duration")) overrides.duration_s = o->duration;
    if (!o->mode.empty()) overrides.mode = executive::mode_named(o->mode);
    if (!o->out.empty()) overrides.output_dir = o->out;
    if (cli.count("--realtime-factor")) overrides.realtime_factor = o->realtime_factor;
    for (const auto& s : o->settings) overrides.settings.push_back({s, "--set " + s});
    // After --set: the dedicated option wins, and its value is a name, not YAML.
    if (!o->can_interface.empty())
      overrides.settings.push_back({"can.interface=" + o->can_interface, "--can-interface " + o->can_interface, true});
    return run_config(o->config, overrides, o->save_state, o->check);
  };
}}};

}  // namespace hilsim::app
