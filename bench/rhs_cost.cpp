// Cost of one right-hand-side evaluation (Subsystem::derivatives) of the
// whole model (monolithic) and of each partition (for a system of FMUs:
// each of its partitions, through the FMI calls), in ns, averaged over 96
// states spread over one engine cycle of a settled run of the given config
// (valves, combustion and injection each cost differently; a model without
// a crankshaft: over 96 steps). A benchmark, not a test: it prints figures;
// bench/results.md records them with the machine.
//
//   build/bench/rhs_cost [CONFIG] [--evaluations N]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/coupling.hpp"

using namespace hilsim;

namespace {

constexpr int kSnapshots = 96;

// (x, u) of every partition at kSnapshots points of one cycle, after 0.3 s.
struct Snapshots {
  std::unique_ptr<executive::CoupledSystem> system;
  std::vector<std::vector<std::vector<double>>> x, u;  // [partition][snapshot]
};

Snapshots settled(const config::RunConfig& cfg, models::Assembly a) {
  std::vector<executive::PartitionSetup> order;
  for (const auto& p : a.partitions) order.push_back({p.name, {"rk4", cfg.communication_step_s}});
  Snapshots s;
  s.system = std::make_unique<executive::CoupledSystem>(std::move(a), std::move(order), cfg.coupling,
                                                        cfg.communication_step_s, cfg.inputs);
  auto& sys = *s.system;
  s.x.resize(sys.num_partitions());
  s.u.resize(sys.num_partitions());
  const auto settle = static_cast<std::int64_t>(0.3 / cfg.communication_step_s);
  // One four-stroke cycle (two revolutions) at the dynamometer's set point.
  double cycle_s = kSnapshots * cfg.communication_step_s;
  for (const auto& in : cfg.inputs)
    if (in.name == "crankshaft.speed_setpoint" && in.value > 0) cycle_s = 120.0 / in.value;
  const auto cycle = std::max<std::int64_t>(kSnapshots, std::llround(cycle_s / cfg.communication_step_s));
  for (std::int64_t k = 0; k < settle + cycle; ++k) {
    for (std::size_t i = 0; i < sys.num_partitions(); ++i) {
      sys.step(i, k);
      if (k >= settle && (k - settle) % (cycle / kSnapshots) == 0 && s.x[i].size() < kSnapshots) {
        s.x[i].emplace_back(sys.state(i).begin(), sys.state(i).end());
        s.u[i].emplace_back(sys.inputs(i).begin(), sys.inputs(i).end());
      }
    }
  }
  return s;
}

// Median over 7 runs of the mean ns per call, cycling through the snapshots.
double ns_per_rhs(const Snapshots& snaps, std::size_t i, long n) {
  const models::Subsystem& s = snaps.system->partition_system(i);
  std::vector<double> dx(s.num_states());
  std::vector<double> runs;
  double sink = 0.0;
  const auto& xs = snaps.x[i];
  const auto& us = snaps.u[i];
  for (int r = 0; r < 7; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (long j = 0; j < n; ++j) {
      const std::size_t q = static_cast<std::size_t>(j) % xs.size();
      s.derivatives(0.0, xs[q], us[q], dx);
      sink += dx[0];
    }
    const auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(n));
  }
  std::sort(runs.begin(), runs.end());
  if (sink == 42.0) std::printf(" ");  // keeps the calls from being optimised away
  return runs[runs.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rhs_cost: ns per right-hand-side evaluation of a run config's model, whole and per partition"};
  std::string path = "configs/engine_2500rpm.yaml";
  long n = 200000;
  app.add_option("CONFIG", path, "run configuration (YAML)")->capture_default_str();
  config::RunConfig loaded;
  app.add_option("--evaluations", n, "evaluations per timed run (7 runs, median)")
      ->capture_default_str()
      ->check(CLI::Range(1L, 1'000'000'000L));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is no error; the rest are bad usage, as in hilsim
  }
  // A built-in model whole and partitioned; a system of FMUs (an engine
  // exported as FMUs: configs/engine_fmus.yaml) as its config groups it.
  std::vector<models::Assembly> assemblies;
  try {
    config::RunConfig cfg = config::load_core_config(path);
    if (cfg.model_name == "system") {
      assemblies.push_back(std::move(cfg.assembly));
    } else {
      const models::Model m = models::make_model(cfg.model_name, config::load_parameters(cfg.parameters_file));
      assemblies.push_back(models::assemble(m, models::single_partition(m, "monolithic")));
      assemblies.push_back(models::assemble(m, models::partitioned(m)));
    }
    loaded = std::move(cfg);
  } catch (const config::ConfigError& e) {
    std::cerr << "rhs_cost: configuration error: " << e.what() << "\n";
    return 2;
  }
  const config::RunConfig& cfg = loaded;

  std::printf("RHS cost, %s, median of 7 x %ld evaluations\n", path.c_str(), n);
  std::printf("  %-12s %7s %11s %9s\n", "subsystem", "states", "indicators", "ns/RHS");
  for (models::Assembly& assembly : assemblies) {
    const Snapshots snaps = settled(cfg, std::move(assembly));
    for (std::size_t i = 0; i < snaps.system->num_partitions(); ++i) {
      const auto& s = snaps.system->partition_system(i);
      std::printf("  %-12s %7zu %11zu %9.0f\n", snaps.system->partition_name(i).c_str(), s.num_states(),
                  s.num_event_indicators(), ns_per_rhs(snaps, i, n));
    }
  }
  return 0;
}
