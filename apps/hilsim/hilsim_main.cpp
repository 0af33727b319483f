// hilsim: the command-line entry point. Exit codes: 0 run completed,
// 1 run ended early (solver failure, stopped), 2 bad usage or configuration,
// 3 the environment cannot run it (no SocketCAN, unwritable output).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "hilsim/can_bridge/can_bridge.hpp"
#include "hilsim/config/run_config.hpp"
#include "hilsim/host/host_check.hpp"
#include "hilsim/logger/lcm_logger.hpp"
#include "hilsim/report/run_folder.hpp"
#include "hilsim/report/run_report.hpp"
#include "hilsim/report/trace_recorder.hpp"

#ifndef HILSIM_VERSION
#define HILSIM_VERSION "unknown"
#endif

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int run(const std::string& config_path, const hilsim::config::Overrides& overrides) {
  using namespace hilsim;
  config::RunConfig cfg;
  try {
    cfg = config::load_run_config(config_path, overrides);
  } catch (const config::ConfigError& e) {
    std::cerr << "hilsim: configuration error: " << e.what() << "\n";
    return 2;
  }

  std::unique_ptr<report::RunFolder> folder;
  try {
    folder = std::make_unique<report::RunFolder>(cfg.output_dir);
  } catch (const report::RunFolderError& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 3;
  }
  executive::CoupledSystem system(cfg.assembly, cfg.partitions, cfg.coupling,
                                  cfg.communication_step_s, cfg.inputs);
  report::TraceRecorder trace(system, cfg.steps(), cfg.trace_every,
                              std::llround(cfg.trace_start_s / cfg.communication_step_s));
  std::vector<executive::Observer*> observers{&trace};
  std::unique_ptr<can_bridge::CanBridge> can;
  if (cfg.can_enabled) {
    can_bridge::Bindings bindings;
    try {
      bindings = can_bridge::load_bindings(cfg.can_bindings_file, can_bridge::compiled_dbc(), system);
    } catch (const config::ConfigError& e) {
      std::cerr << "hilsim: configuration error: " << e.what() << "\n";
      return 2;
    }
    try {
      can = std::make_unique<can_bridge::CanBridge>(
          std::make_unique<can_bridge::CanSocket>(can_bridge::CanSocket::open(cfg.can_interface, bindings.receive_ids())),
          std::move(bindings), system,
          can_bridge::CanBridgeSettings{static_cast<std::size_t>(cfg.can_queue_ticks),
                                        {cfg.can_cpu, cfg.can_priority, false}});
    } catch (const can_bridge::CanError& e) {
      std::cerr << "hilsim: CAN is enabled (can.enabled in " << cfg.file << ") but " << e.what() << "\n";
      return 3;
    }
    observers.push_back(can.get());
  }

  // The run is set up (bindings read, bus open): the earlier run's files
  // go now, before the logger creates its log file.
  std::vector<std::string> cleared;
  try {
    cleared = folder->clear();
  } catch (const report::RunFolderError& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 3;
  }
  std::unique_ptr<logger::LcmLogger> log;
  if (cfg.log_enabled) {
    logger::LoggerSettings ls{logger::resolve_url(cfg.log_url, cfg.output_dir),
                              static_cast<std::size_t>(cfg.log_ring_capacity),
                              cfg.log_drain_period_s,
                              cfg.log_every,
                              cfg.log_channel_every,
                              {cfg.log_cpu, cfg.log_priority, false}};
    try {
      std::vector<executive::EventCatalog> producers;
      if (can) producers.push_back(can->event_catalog());
      log = std::make_unique<logger::LcmLogger>(system, cfg.workers, std::move(producers), std::move(ls));
    } catch (const config::ConfigError& e) {
      std::cerr << "hilsim: configuration error: " << e.what() << "\n";
      return 2;
    } catch (const logger::LoggerError& e) {
      std::cerr << "hilsim: logging is enabled (logging.enabled in " << cfg.file << ") but " << e.what() << "\n";
      return 3;
    }
  }

  executive::ExecutiveSettings settings;
  settings.probe = log.get();
  settings.mode = cfg.mode;
  settings.realtime_factor = cfg.realtime_factor;
  settings.steps = cfg.steps();
  settings.workers = cfg.workers;
  settings.overrun_policy = cfg.overrun_policy;
  settings.pacing = cfg.pacing;
  settings.spin_margin_ns = std::llround(cfg.spin_margin_us * 1e3);
  settings.cpu_latency_us = cfg.cpu_latency_us;
  settings.stop_after_n = static_cast<std::uint64_t>(cfg.stop_after_n);
  executive::Executive exec(system, settings, observers);
  // The host as the run found it, for the worker CPUs (all when one is unpinned).
  std::vector<host::Finding> host_findings;
  if (cfg.mode == executive::Mode::realtime) {
    std::vector<int> cpus;
    for (const auto& w : cfg.workers) {
      if (w.rt.core < 0) {
        cpus.clear();
        break;
      }
      cpus.push_back(w.rt.core);
    }
    std::sort(cpus.begin(), cpus.end());
    try {
      host_findings = host::check_host(cpus);
    } catch (const std::exception& e) {
      // The check informs the report; it must never stop a run.
      host_findings.push_back({"host check", host::Status::warn, std::string("could not run: ") + e.what(), ""});
    }
  }

  std::size_t states = 0, indicators = 0;
  for (std::size_t i = 0; i < system.num_partitions(); ++i) {
    states += system.partition_system(i).num_states();
    indicators += system.partition_system(i).num_event_indicators();
  }
  std::cout << "hilsim " << HILSIM_VERSION << ": " << cfg.file << "\n"
            << "  model " << cfg.model_name << " (" << cfg.layout << "): " << states << " states, " << indicators
            << " event indicators, " << system.num_partitions() << " partition(s), coupling " << executive::to_string(cfg.coupling)
            << ", communication step " << cfg.communication_step_s * 1e6 << " us\n"
            << "  mode " << (cfg.mode == executive::Mode::realtime ? "realtime" : "as fast as possible");
  if (cfg.mode == executive::Mode::realtime) std::cout << " x" << cfg.realtime_factor << ", pacing " << executive::to_string(cfg.pacing);
  std::cout << ", " << cfg.duration_s << " s simulated\n";
  for (const auto& warn : exec.warnings()) std::cout << "  warning: " << warn << "\n";
  if (can) {
    std::cout << "  CAN on " << cfg.can_interface << ": " << can->stats().transmit.size() << " frames out, "
              << can->stats().receive.size() << " command frames in (" << cfg.can_bindings_file << ")\n";
    if (cfg.mode == executive::Mode::afap)
      std::cout << "  note: as fast as possible, frames go out at simulation speed, not on their wall-clock cycle\n";
  }
  if (log) std::cout << "  LCM log on " << log->stats().url << "\n";
  if (!cleared.empty())
    std::cout << "  cleared the earlier run's " << config::join(cleared) << " in " << cfg.output_dir
              << " (a run owns its folder: give each run its own --out to keep them)\n";
  std::cout << std::flush;

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // The live status line goes to a terminal only; logs stay clean.
  const bool tty = isatty(STDERR_FILENO);
  if (log)
    log->start({HILSIM_VERSION, cfg.file, cfg.model_name, cfg.layout,
                executive::to_string(cfg.mode), cfg.realtime_factor, cfg.steps()});
  if (can) can->start(exec, log.get(), 0);  // producer 0 of the logger's list
  executive::RunResult result = exec.run(g_stop, [tty](const executive::Progress& p) {
    if (!tty) return;
    std::fprintf(stderr, "\r  t = %8.3f s  real-time factor %5.3f  overruns %llu ", p.sim_time_s,
                 p.wall_time_s > 0 ? p.sim_time_s / p.wall_time_s : 0.0, static_cast<unsigned long long>(p.overruns));
  });
  if (tty) std::fprintf(stderr, "\n");
  // The trace ends with the outputs at the end time (t = duration), which
  // no step produced.
  if (result.outputs_step == result.steps_done) trace.on_step_end(result.outputs_step, system);
  if (can) can->stop();
  if (log) log->stop(result.steps_done);  // after the bridge: its last events are in

  report::RunRecord record{cfg, system, result, executive::read_machine_context(), host_findings,
                           can ? &can->stats() : nullptr, log ? &log->stats() : nullptr};
  report::print_summary(std::cout, record);
  const std::string json_path = cfg.output_dir + "/report.json";
  const std::string csv_path = cfg.output_dir + "/outputs.csv";
  const std::string timing_path = cfg.output_dir + "/step_timing.csv";
  try {
    report::write_json(json_path, report::to_json(record));
    trace.write_csv(csv_path);
    report::write_step_timing_csv(timing_path, result);
  } catch (const std::runtime_error& e) {
    std::cerr << "hilsim: " << e.what() << "\n";
    return 3;
  }
  std::cout << "Report: " << json_path << ", " << csv_path << ", " << timing_path << "\n";
  return result.end == executive::RunResult::End::completed ? 0 : 1;
}

int check_host(const std::string& cpu_list) {
  using namespace hilsim;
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
  run_cmd->add_option("--mode", mode, "realtime or afap (overrides run.mode)")
      ->check(CLI::IsMember({"realtime", "afap"}));
  run_cmd->add_option("--out", out, "output folder (overrides run.output_dir)");
  run_cmd->add_option("--realtime-factor", realtime_factor,
                      "simulated s per wall s, e.g. 0.1 in the qemu guest (overrides run.realtime_factor)")
      ->check(CLI::Range(1e-3, 1e3));
  run_cmd->add_option("--can-interface", can_interface, "CAN interface (overrides can.interface)");
  run_cmd->add_option("--set", settings, "KEY=VALUE: any configuration key, dotted (executive.coupling=strict)");

  std::string check_cpus;
  CLI::App* check_cmd = app.add_subcommand(
      "check-host", "what decides real-time quality on this host: each item OK, WARN or FAIL with its fix; "
                    "exit 1 if any FAILs");
  check_cmd->add_option("--cpus", check_cpus, "the CPUs that will carry workers, e.g. 0,1 or 2-3 (default: all online)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  if (check_cmd->parsed()) return check_host(check_cpus);

  hilsim::config::Overrides overrides;
  if (run_cmd->count("--duration")) overrides.duration_s = duration;
  if (!mode.empty())
    overrides.mode = mode == "afap" ? hilsim::executive::Mode::afap : hilsim::executive::Mode::realtime;
  if (!out.empty()) overrides.output_dir = out;
  if (run_cmd->count("--realtime-factor")) overrides.realtime_factor = realtime_factor;
  if (!can_interface.empty()) overrides.can_interface = can_interface;
  overrides.settings = settings;
  try {
    return run(config_path, overrides);
  } catch (const std::exception& e) {
    // Anything not foreseen still reaches the user as one line, not a trace.
    std::cerr << "hilsim: error: " << e.what() << "\n";
    return 1;
  }
}
