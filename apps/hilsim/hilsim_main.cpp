// hilsim: the command-line entry point and the composition root: it lists
// the run plugins and runs parse -> load -> build -> run -> report. Exit
// codes: 0 run completed (or ended by its model), 1 run ended early (solver
// failure, stopped),
// 2 bad usage or configuration (config::ConfigError), 3 the environment
// cannot run it (executive::EnvironmentError: no SocketCAN, unwritable
// output).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <functional>
#include <filesystem>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/environment_error.hpp"
#include "hilsim/executive/state_file.hpp"
#include "hilsim/host/host_check.hpp"
#include "hilsim/report/run_folder.hpp"
#include "hilsim/report/run_report.hpp"
#include "fmu_commands.hpp"
#include "hilsim/fmu_export/package.hpp"
#include "hilsim/fmu/fmu.hpp"
#include "plugins.hpp"

#ifndef HILSIM_VERSION
#define HILSIM_VERSION "unknown"
#endif

namespace {

using namespace hilsim;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

using app::plugin_setups;
using app::pointers;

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
    b.plugins.add(setup->build({cfg, *b.system, b.plugins.catalogs()}));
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
  const fs::path folder = fs::absolute(file).parent_path();
  fs::create_directories(folder, ec);
  if (ec) throw executive::EnvironmentError("--save-state " + file + ": cannot create its folder " + folder.string() + ": " + ec.message());
  if (access(folder.c_str(), W_OK | X_OK) != 0)
    throw executive::EnvironmentError("--save-state " + file + ": cannot write in " + folder.string() + ": " + std::strerror(errno));
}

// parse (main) -> load -> build -> run -> report.
int run(const std::string& config_path, const config::Overrides& overrides, const std::string& save_state = "",
        bool check_only = false) {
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

// The one place errors become exit codes (see the top of this file).
int exit_code_of(const std::function<int()>& command) {
  try {
    return command();
  } catch (const config::ConfigError& e) {
    std::cerr << "hilsim: configuration error: " << e.what() << "\n";
    return 2;
  } catch (const fmu::FmuError& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 2;
  } catch (const models::ParameterError& e) {  // export-fmu's; a run reports them as configuration errors
    std::cerr << "hilsim: " << e.what() << "\n";
    return 2;
  } catch (const models::AssemblyError& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 2;
  } catch (const fmu_export::ExportError& e) {  // no FMU binary, an unwritable file
    std::cerr << "hilsim: " << e.what() << "\n";
    return 3;
  } catch (const executive::EnvironmentError& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    // Anything not foreseen still reaches the user as one line, not a trace.
    std::cerr << "hilsim: error: " << e.what() << "\n";
    return 1;
  }
}

int config_reference() {
  std::vector<const config::KeyTable*> tables = config::core_keys();
  const auto setups = plugin_setups();
  for (const auto& s : setups) tables.push_back(&s->keys());
  config::print_reference(std::cout, tables);
  return 0;
}

int check_host(const std::string& cpu_list) {
  std::vector<int> cpus;
  try {
    if (!cpu_list.empty()) cpus = host::parse_cpu_list(cpu_list);
  } catch (const std::invalid_argument& e) {
    std::cerr << "hilsim check-host: --cpus " << e.what() << "\n";
    return 2;
  }
  const auto findings = host::check_host(cpus);
  std::cout << "hilsim check-host: what decides real-time quality here (for the CPUs that carry workers)\n";
  host::print_findings(std::cout, findings);
  const host::Counts n = host::count(findings);
  std::cout << n.ok << " OK, " << n.warn << " WARN, " << n.fail << " FAIL\n";
  return n.fail ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hilsim: real-time partitioned engine simulator"};
  app.set_version_flag("--version", std::string("hilsim ") + HILSIM_VERSION);
  app.require_subcommand(1);

  std::string config_path, mode, out, can_interface;
  std::vector<std::string> settings;
  double duration = 0, realtime_factor = 0;
  CLI::App* run_cmd = app.add_subcommand("run", "run a configuration and write its report");
  run_cmd->add_option("CONFIG", config_path, "run configuration (YAML)")->required();
  // A number of seconds above 0, said in those words (CLI11's range text prints DBL_MAX).
  const CLI::Validator seconds(
      [](std::string& text) {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        return used == text.size() && v > 0 ? std::string() : "expected a number of seconds above 0, got '" + text + "'";
      },
      "SECONDS");
  run_cmd->add_option("--duration", duration, "simulated seconds (overrides run.duration_s)")->check(seconds);
  std::string save_state;
  run_cmd->add_option("--save-state", save_state,
                      "write the run's state at its end to FILE, to go on from there (run.initial_state: FILE)");
  run_cmd->add_option("--mode", mode, "realtime, afap or lockstep (overrides run.mode)")
      ->check(CLI::IsMember({"realtime", "afap", "lockstep"}));
  run_cmd->add_option("--out", out, "output folder (overrides run.output_dir)");
  run_cmd->add_option("--realtime-factor", realtime_factor,
                      "simulated s per wall s, e.g. 0.1 in a guest (overrides run.realtime_factor)")
      ->check(CLI::Range(1e-3, 1e3));
  run_cmd->add_option("--can-interface", can_interface, "CAN interface (overrides can.interface)");
  run_cmd->add_option("--set", settings, "KEY=VALUE: any configuration key, dotted (executive.coupling=strict)");
  bool check_only = false;
  run_cmd->add_flag("--check", check_only, "read and check the configuration (its keys, parameters, bindings and faults), then exit");

  std::string check_cpus;
  CLI::App* check_cmd = app.add_subcommand(
      "check-host", "what decides real-time quality on this host: each item OK, WARN or FAIL with its fix; "
                    "exit 1 if any FAILs");
  check_cmd->add_option("--cpus", check_cpus, "the CPUs that will carry workers, e.g. 0,1 or 2-3 (default: all online)");
  std::string inspect_path;
  CLI::App* inspect_cmd = app.add_subcommand("inspect", "an FMU's variables (name, causality, variability, type, unit, start) and capabilities");
  inspect_cmd->add_option("FMU", inspect_path, "the .fmu file")->required();

  hilsim::app::SimulateOptions sim;
  double sim_duration = 0, sim_step = 0, sim_interval = 0, sim_rtol = 0;
  std::string sim_mode = "afap";
  hilsim::app::ExportOptions exp;
  CLI::App* export_cmd = app.add_subcommand(
      "export-fmu", "a built-in model, or one partition of it, as an FMI 2.0/3.0 model-exchange FMU for other tools");
  export_cmd->add_option("--config", exp.config, "a run configuration: its model, parameter file and inputs (as start values)");
  export_cmd->add_option("--model", exp.model, "a built-in model (instead of --config), e.g. engine");
  export_cmd->add_option("--parameters", exp.parameters, "its parameter file (with --model), e.g. configs/params/engine.yaml");
  export_cmd->add_option("--partition", exp.partitions,
                         "a partition of the model's partitioned layout (e.g. cyl1); '*' every one, into the folder -o; "
                         "none: the whole model (monolithic)");
  export_cmd->add_option("--fmi", exp.fmi_version, "FMI version, 2 (default) or 3")->check(CLI::IsMember({2, 3}));
  export_cmd->add_option("-o,--out", exp.out, "the .fmu to write (a folder with --partition '*')")->required();
  CLI::App* simulate_cmd = app.add_subcommand(
      "simulate", "one FMU (FMI 2.0/3.0 model exchange) as one partition, like fmpy simulate: writes the run "
                  "configuration (simulate.yaml) into the output folder and runs it");
  simulate_cmd->add_option("FMU", sim.fmu, "the .fmu file")->required();
  simulate_cmd->add_option("--duration", sim_duration, "simulated seconds (default: the FMU's stopTime, else 1)")->check(seconds);
  simulate_cmd->add_option("--output-interval", sim_interval, "seconds between output rows, the communication step (default: duration / 500)")->check(seconds);
  simulate_cmd->add_option("--step", sim_step, "solver step, or CVODE's longest (default: the output interval; fixed-step methods a tenth of it)")->check(seconds);
  simulate_cmd->add_option("--solver", sim.solver, "euler, rk4, linearly_implicit_euler, cvode_bdf (default) or cvode_adams");
  simulate_cmd->add_option("--rtol", sim_rtol, "CVODE's relative tolerance (default 1e-4)")->check(CLI::Range(1e-14, 1.0));
  simulate_cmd->add_option("--set", sim.start_values, "VARIABLE=VALUE: a start value of a parameter, input or state");
  simulate_cmd->add_option("--mode", sim_mode, "afap (default) or realtime")->check(CLI::IsMember({"realtime", "afap"}));
  simulate_cmd->add_option("--out", sim.out, "output folder (default runs/<modelIdentifier>)");

  CLI::App* reference_cmd = app.add_subcommand(
      "config-reference", "every configuration key with its type, default and meaning (docs/configuration.md)");

  // An unknown command, or an option its command does not have: said with the closest name.
  std::vector<std::string> commands;
  for (const CLI::App* c : app.get_subcommands({})) commands.push_back(c->get_name());
  if (argc > 1 && argv[1][0] != '-' && std::find(commands.begin(), commands.end(), argv[1]) == commands.end()) {
    std::cerr << "hilsim: '" << argv[1] << "' is not a command" << config::did_you_mean(argv[1], commands)
              << "; the commands: " << config::join(commands) << " (hilsim --help)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    for (const CLI::App* c : app.get_subcommands()) {
      std::vector<std::string> options;
      for (const CLI::Option* o : c->get_options())
        for (const std::string& name : o->get_lnames()) options.push_back("--" + name);
      for (const std::string& extra : c->remaining())
        if (extra.rfind("--", 0) == 0)
          if (const std::string hint = config::did_you_mean(extra.substr(0, extra.find('=')), options); !hint.empty())
            std::cerr << "hilsim " << c->get_name() << ": no option " << extra.substr(0, extra.find('=')) << hint << "\n";
    }
    return 2;
  }

  if (check_cmd->parsed()) return check_host(check_cpus);
  if (reference_cmd->parsed()) return exit_code_of(config_reference);
  if (inspect_cmd->parsed()) return exit_code_of([&] { return hilsim::app::inspect(inspect_path), 0; });
  if (export_cmd->parsed()) return exit_code_of([&] { return hilsim::app::export_fmus(exp), 0; });
  if (simulate_cmd->parsed()) {
    if (simulate_cmd->count("--duration")) sim.duration_s = sim_duration;
    if (simulate_cmd->count("--step")) sim.step_s = sim_step;
    if (simulate_cmd->count("--output-interval")) sim.output_interval_s = sim_interval;
    if (simulate_cmd->count("--rtol")) sim.rtol = sim_rtol;
    sim.realtime = sim_mode == "realtime";
    return exit_code_of([&] {
      const hilsim::app::SimulateRun simulate = hilsim::app::write_simulate_config(sim);
      for (const std::string& note : simulate.notes) std::cout << "hilsim simulate: " << note << "\n";
      return run(simulate.config, simulate.overrides);
    });
  }

  hilsim::config::Overrides overrides;
  if (run_cmd->count("--duration")) overrides.duration_s = duration;
  if (!mode.empty())
    overrides.mode = mode == "afap"       ? hilsim::executive::Mode::afap
                     : mode == "lockstep" ? hilsim::executive::Mode::lockstep
                                          : hilsim::executive::Mode::realtime;
  if (!out.empty()) overrides.output_dir = out;
  if (run_cmd->count("--realtime-factor")) overrides.realtime_factor = realtime_factor;
  for (const auto& s : settings) overrides.settings.push_back({s, "--set " + s});
  // After --set: the dedicated option wins, and its value is a name, not YAML.
  if (!can_interface.empty())
    overrides.settings.push_back({"can.interface=" + can_interface, "--can-interface " + can_interface, true});
  return exit_code_of([&] { return run(config_path, overrides, save_state, check_only); });
}
