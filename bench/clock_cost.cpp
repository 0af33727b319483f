// What a worker's clock reads cost: one now_ns() of each executive clock
// (CLOCK_MONOTONIC, and the TSC where this CPU keeps one), in ns, the
// fastest of five rounds of N calls, and what the timing of one step costs
// with it (a worker reads its clock 2 + P times a step for P partitions).
// A benchmark, not a test: it prints figures; bench/results.md records them
// with the machine (the host, and User-Mode Linux, where a clock_gettime is
// a system call that traps into the UML kernel).
//
//   build/bench/clock_cost [--calls N] [--partitions P]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include "hilsim/executive/clock.hpp"

using namespace hilsim;

namespace {

double ns_per_call(executive::Clock& clock, int calls) {
  double best = 1e300;
  for (int round = 0; round < 5; ++round) {
    std::int64_t sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) sink += clock.now_ns();
    const auto t1 = std::chrono::steady_clock::now();
    if (sink == 42) std::puts("");  // keeps the reads
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cost of the executive's clock reads"};
  int calls = 200'000, partitions = 5;
  app.add_option("--calls", calls, "calls per round")->check(CLI::PositiveNumber);
  app.add_option("--partitions", partitions, "partitions on the worker (the engine on one worker: 5)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  std::printf("%-18s %12s %22s  %s\n", "clock", "ns per read", "us per step's timing", "reason");
  for (auto choice : {executive::ClockChoice::monotonic, executive::ClockChoice::automatic}) {
    auto clock = executive::make_clock(choice);
    const executive::ClockReport r = clock->report();
    const double ns = ns_per_call(*clock, calls);
    std::printf("%-18s %12.1f %22.3f  %s\n", r.source.c_str(), ns, ns * (2 + partitions) / 1e3, r.reason.c_str());
  }
}
