#include "hilsim/executive/executive.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <thread>
#include <time.h>
#include <unistd.h>

#include "fake_clock.hpp"
#include "test_systems.hpp"
#include "two_lags_exact.hpp"

namespace hilsim::executive {
namespace {

CoupledSystem two_lags(double h, Coupling coupling = Coupling::relaxed) {
  models::Model m = testing::two_lags_model(0.5);
  return CoupledSystem(models::assemble(m, models::one_partition_per_component(m)),
                       {{"lag1", {"rk4", h / 2}}, {"lag2", {"rk4", h / 2}}}, coupling, h, {{"lag1.u", 1.0}});
}

// Unpinned, SCHED_OTHER, memory unlocked: tests must not depend on privileges.
ExecutiveSettings settings(Mode mode, std::int64_t steps, std::vector<std::vector<std::size_t>> workers = {},
                           double factor = 1.0) {
  ExecutiveSettings s;
  s.mode = mode;
  s.realtime_factor = factor;
  s.steps = steps;
  for (auto& parts : workers) s.workers.push_back({{-1, 0, false}, std::move(parts)});
  return s;
}

// Copies every output of every step, to compare runs bit for bit.
class Recorder final : public Observer {
 public:
  explicit Recorder(std::size_t steps) { values.reserve(2 * steps); }
  void on_step_end(std::int64_t k, const CoupledSystem& s) override {
    values.push_back(s.outputs(0, k)[0]);
    values.push_back(s.outputs(1, k)[0]);
  }
  std::vector<double> values;
};

std::vector<double> outputs_of(Coupling coupling, Mode mode, std::vector<std::vector<std::size_t>> workers) {
  const std::int64_t steps = 200;
  std::atomic<bool> stop{false};
  auto sys = two_lags(1e-3, coupling);
  Recorder rec(steps);
  RunResult r = Executive(sys, settings(mode, steps, std::move(workers)), {&rec}).run(stop);
  EXPECT_EQ(r.steps_done, steps);
  EXPECT_EQ(r.end, RunResult::End::completed);
  return rec.values;
}

TEST(Executive, OutputsAreBitIdenticalAcrossModesAndWorkerLayouts) {
  for (Coupling c : {Coupling::relaxed, Coupling::strict}) {
    auto reference = outputs_of(c, Mode::afap, {{0, 1}});
    ASSERT_EQ(reference.size(), 400u);
    EXPECT_EQ(outputs_of(c, Mode::realtime, {{0, 1}}), reference);
    EXPECT_EQ(outputs_of(c, Mode::afap, {{0}, {1}}), reference);
    EXPECT_EQ(outputs_of(c, Mode::realtime, {{1}, {0}}), reference);
  }
  // and the two couplings really differ
  EXPECT_NE(outputs_of(Coupling::relaxed, Mode::afap, {{0, 1}}), outputs_of(Coupling::strict, Mode::afap, {{0, 1}}));
}

// A model that asks to end the run (FMI's terminateSimulation) ends it
// cleanly: every partition stops before the same step, the outputs at that
// time are published, and the reason names the partition.
// The two lags beside a scheduler whose event at t = 0.6 s asks to end the run.
CoupledSystem lags_and_an_ending_model() {
  models::Model m = testing::two_lags_model(0.5);
  m.components.push_back(std::make_shared<testing::Scheduler>(0.3, models::kNoEvent, models::kNoEvent, 0.5));
  return CoupledSystem(models::assemble(m, models::one_partition_per_component(m)),
                       {{"lag1", {"rk4", 5e-3}}, {"lag2", {"rk4", 5e-3}}, {"scheduler", {"rk4", 5e-3}}},
                       Coupling::relaxed, 1e-2, {{"lag1.u", 1.0}});
}

TEST(Executive, AModelThatAsksToEndTheRunEndsItCleanly) {
  CoupledSystem sys = lags_and_an_ending_model();
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, settings(Mode::afap, 100, {{0, 1, 2}})).run(stop);
  EXPECT_EQ(r.end, RunResult::End::terminated) << r.end_reason;
  EXPECT_EQ(r.steps_done, 60);  // the event at t = 0.6 s, the end of step 59
  EXPECT_EQ(r.outputs_step, 60);
  EXPECT_NE(r.end_reason.find("partition 'scheduler' asked to end the run at t = 0.6 s"), std::string::npos)
      << r.end_reason;
}

// On two workers the other may already have started a later step when the
// request comes (relaxed coupling lets it run ahead on lag1's published
// outputs; and the event at 0.6 s, the boundary of steps 59 and 60, may be
// taken at the start of step 60 by rounding). The run then ends before the
// first step no worker has started, as a stop does, still cleanly: after
// step 59, 60 or 61.
TEST(Executive, AModelThatAsksToEndTheRunOnTwoWorkersEndsBeforeTheFirstStepNotStarted) {
  CoupledSystem sys = lags_and_an_ending_model();
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, settings(Mode::afap, 100, {{0, 2}, {1}})).run(stop);
  EXPECT_EQ(r.end, RunResult::End::terminated) << r.end_reason;
  EXPECT_GE(r.steps_done, 60);
  EXPECT_LE(r.steps_done, 62);
  EXPECT_EQ(r.outputs_step, r.steps_done);
}

TEST(Executive, RealTimePacesToTheWallClock) {
  std::atomic<bool> stop{false};
  auto sys = two_lags(2e-3);
  auto t0 = std::chrono::steady_clock::now();
  // factor 0.5: 0.1 s simulated take 0.2 s of wall time
  RunResult r = Executive(sys, settings(Mode::realtime, 50, {{0}, {1}}, 0.5)).run(stop);
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(wall, 0.2);
  EXPECT_GE(r.wall_time_s, 0.2);
  ASSERT_EQ(r.workers.size(), 2u);
  EXPECT_EQ(r.workers[1].wake_latency.count(), 50u);
  EXPECT_EQ(r.workers[1].steps.size(), 50u);
}

// The wall time ends when the last worker finishes, not when the main
// thread's status loop (which looks every 250 ms) notices: a run of a few
// microseconds of work must not report a quarter of a second.
TEST(Executive, WallTimeEndsWithTheLastWorkerNotTheStatusLoop) {
  std::atomic<bool> stop{false};
  auto sys = two_lags(1e-3);
  int calls = 0;
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = Executive(sys, settings(Mode::afap, 20, {{0}, {1}})).run(stop, [&](const Progress&) { ++calls; });
  const double elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.steps_done, 20);
  EXPECT_GT(r.wall_time_s, 0.0);
  EXPECT_LE(r.wall_time_s, elapsed_s);
  EXPECT_LT(r.wall_time_s, 0.2);
  EXPECT_LT(elapsed_s, 0.2);  // and run() returns as soon as the workers are done
}

// After N steps the outputs at the end time t_N are published too: a 0.1 s
// run ends with y(0.1 s), whatever the mode and layout; a failed run does not.
TEST(Executive, ACleanRunEndsWithTheOutputsAtItsEndTime) {
  for (Mode mode : {Mode::afap, Mode::realtime})
    for (auto workers : {std::vector<std::vector<std::size_t>>{{0, 1}}, {{0}, {1}}}) {
      std::atomic<bool> stop{false};
      auto sys = two_lags(1e-3);
      RunResult r = Executive(sys, settings(mode, 100, workers)).run(stop);
      ASSERT_EQ(r.steps_done, 100);
      ASSERT_EQ(r.outputs_step, 100);
      EXPECT_NEAR(sys.outputs(0, 100)[0], 1.0 - std::exp(-0.1 / 0.5), 1e-9);  // lag1, tau 0.5 s
    }
}

TEST(Executive, StopFlagEndsTheRunEarly) {
  std::atomic<bool> stop{true};
  auto sys = two_lags(1e-3);
  RunResult r = Executive(sys, settings(Mode::afap, 100)).run(stop);
  EXPECT_EQ(r.end, RunResult::End::stopped);
  EXPECT_EQ(r.steps_done, 0);
}

// A signal lands while one worker is a step ahead of the other: the run
// must still end after the same step on every worker, so that every
// partition's figures count exactly the steps done (seen broken: 1483
// turnarounds for 1482 steps). The probe makes that moment happen: worker 1
// raises the stop once worker 0 has already stepped the next step.
class StopWhileAhead final : public StepProbe {
 public:
  StopWhileAhead(std::atomic<bool>& stop, std::int64_t at) : stop_(stop), at_(at) {}
  void on_partitions_stepped(std::size_t w, std::int64_t k, const CoupledSystem&) override {
    if (w == 0) ahead_.store(k);
    if (w != 1 || k != at_) return;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (ahead_.load() < k + 1 && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
    stop_.store(true);
  }
  void on_step_timed(std::size_t, std::int64_t, const StepRecord&) override {}
  std::atomic<std::int64_t> ahead_{-1};

 private:
  std::atomic<bool>& stop_;
  std::int64_t at_;
};

TEST(Executive, AStopEndsEveryWorkerAfterTheSameStep) {
  for (std::int64_t at : {0, 1, 7, 100}) {
    std::atomic<bool> stop{false};
    auto sys = two_lags(1e-3);
    StopWhileAhead probe(stop, at);
    ExecutiveSettings s = settings(Mode::afap, 10'000, {{0}, {1}});
    s.probes = {&probe};
    RunResult r = Executive(sys, s).run(stop);
    ASSERT_EQ(r.end, RunResult::End::stopped);
    ASSERT_GE(probe.ahead_.load(), at + 1);  // the situation happened
    EXPECT_LT(r.steps_done, 10'000);
    for (std::size_t i = 0; i < 2; ++i)
      EXPECT_EQ(r.partition_execution[i].count(), static_cast<std::uint64_t>(r.steps_done)) << "stop at " << at;
    for (const auto& w : r.workers) EXPECT_EQ(w.execution.count(), static_cast<std::uint64_t>(r.steps_done));
  }
}

// Every pacing waits for the same releases on the real clock: same
// outputs, one wake-up per step, never before its release. How each waits
// is judged on the fake clock (EachPacingWaitsItsOwnWay); the CPU share of
// each mode here is printed as a figure, not judged: it depends on what
// else the machine runs.
TEST(Executive, EveryPacingKeepsTheReleasesAndTheOutputs) {
  const std::int64_t steps = 100;
  auto cpu_s = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
  };
  auto run_with = [&](Pacing pacing, std::int64_t margin_ns, double& cpu_share) {
    std::atomic<bool> stop{false};
    auto sys = two_lags(1e-3);
    Recorder rec(steps);
    ExecutiveSettings s = settings(Mode::realtime, steps, {{0, 1}});
    s.pacing = pacing;
    s.spin_margin_ns = margin_ns;
    Executive exec(sys, s, {&rec});
    const double cpu0 = cpu_s();
    RunResult r = exec.run(stop);
    cpu_share = (cpu_s() - cpu0) / r.wall_time_s;
    EXPECT_EQ(r.end, RunResult::End::completed);
    EXPECT_EQ(r.workers[0].wake_latency.count(), static_cast<std::uint64_t>(steps));
    EXPECT_GE(r.workers[0].wake_latency.min_ns(), 0) << to_string(pacing);
    EXPECT_GE(r.wall_time_s, 0.1);
    return rec.values;
  };
  double sleeping = 0, spinning = 0, hybrid_short = 0, hybrid_long = 0;
  const auto slept = run_with(Pacing::sleep, 0, sleeping);
  EXPECT_EQ(run_with(Pacing::spin, 0, spinning), slept);
  EXPECT_EQ(run_with(Pacing::hybrid, 200'000, hybrid_short), slept);
  EXPECT_EQ(run_with(Pacing::hybrid, 5'000'000, hybrid_long), slept);  // margin beyond the period: polls throughout
  std::printf("CPU time / wall time: sleep %.3f, spin %.3f, hybrid 200 us %.3f, hybrid 5 ms %.3f\n", sleeping,
              spinning, hybrid_short, hybrid_long);
}

MachineContext machine(long rt_runtime_us, long rt_period_us = 1'000'000) {
  MachineContext m;
  m.rt_runtime_us = rt_runtime_us;
  m.rt_period_us = rt_period_us;
  return m;
}

ExecutiveSettings polling(Pacing pacing, std::vector<int> cpus, int priority = 80, std::int64_t steps = 20'000) {
  ExecutiveSettings s;
  s.steps = steps;
  s.pacing = pacing;
  s.spin_margin_ns = 100'000;
  for (std::size_t w = 0; w < cpus.size(); ++w) s.workers.push_back({{cpus[w], priority, false}, {w}});
  return s;
}

bool any_mentions(const std::vector<std::string>& warnings, const std::string& text) {
  for (const auto& w : warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

TEST(PacingHazards, APollingWorkerOnEveryCpuIsNamedWithTheRemedy) {
  // 1 ms period, 20 s: spin on both CPUs of a 2-CPU machine, no throttling.
  auto w = pacing_hazards(polling(Pacing::spin, {0, 1}), 1'000'000, machine(-1), 2);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("every CPU this process may use (2)"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("executive.workers"), std::string::npos) << w[0];
  // One CPU left free: nothing to say. Unpinned workers count as a CPU each.
  EXPECT_TRUE(pacing_hazards(polling(Pacing::spin, {1}), 1'000'000, machine(-1), 2).empty());
  EXPECT_FALSE(pacing_hazards(polling(Pacing::spin, {-1, -1}), 1'000'000, machine(-1), 2).empty());
  // Sleeping, SCHED_OTHER or as fast as possible: nothing polls at FIFO priority.
  EXPECT_TRUE(pacing_hazards(polling(Pacing::sleep, {0, 1}), 1'000'000, machine(950'000), 2).empty());
  EXPECT_TRUE(pacing_hazards(polling(Pacing::spin, {0, 1}, 0), 1'000'000, machine(950'000), 2).empty());
  ExecutiveSettings afap = polling(Pacing::spin, {0, 1});
  afap.mode = Mode::afap;
  EXPECT_TRUE(pacing_hazards(afap, 1'000'000, machine(950'000), 2).empty());
}

TEST(PacingHazards, ThrottlingThatWouldStopAPollingWorkerIsNamed) {
  // Spin for 20 s under the stock 950 ms per 1 s budget.
  auto w = pacing_hazards(polling(Pacing::spin, {1}), 1'000'000, machine(950'000), 2);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("sched_rt_runtime_us = 950000 of 1000000"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("for 50 ms of every 1000 ms"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("sysctl -w kernel.sched_rt_runtime_us=-1"), std::string::npos) << w[0];
  // Hybrid with a margin as long as the period polls throughout; a short one does not.
  EXPECT_TRUE(any_mentions(pacing_hazards(polling(Pacing::hybrid, {1}), 50'000, machine(950'000), 2), "throttling"));
  EXPECT_TRUE(pacing_hazards(polling(Pacing::hybrid, {1}), 1'000'000, machine(950'000), 2).empty());
  // A run shorter than the budget is never throttled; nor is one with throttling off.
  EXPECT_TRUE(pacing_hazards(polling(Pacing::spin, {1}, 80, 500), 1'000'000, machine(950'000), 2).empty());
  EXPECT_TRUE(pacing_hazards(polling(Pacing::spin, {1}), 1'000'000, machine(-1), 2).empty());
}

TEST(CpuLatencyRequest, WritesTheValueAndHoldsItUntilDestroyed) {
  // A regular file stands in for the device: what is written is what the
  // kernel would read, and a descriptor held open is visible in /proc.
  const std::string path = (std::filesystem::temp_directory_path() / ("hilsim_qos_" + std::to_string(getpid()))).string();
  std::ofstream(path).close();
  auto fds_on = [&] {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
      std::error_code ec;
      if (std::filesystem::read_symlink(e.path(), ec) == path) ++n;
    }
    return n;
  };
  {
    CpuLatencyRequest req(7, path);
    EXPECT_TRUE(req.obtained().held);
    EXPECT_EQ(req.obtained().requested_us, 7);
    EXPECT_TRUE(req.obtained().warning.empty());
    EXPECT_EQ(fds_on(), 1);
    std::ifstream f(path, std::ios::binary);
    std::int32_t v = -1;
    ASSERT_TRUE(f.read(reinterpret_cast<char*>(&v), sizeof v));
    EXPECT_EQ(v, 7);
  }
  EXPECT_EQ(fds_on(), 0);  // released with the object
  std::filesystem::remove(path);
}

TEST(CpuLatencyRequest, RefusalIsAWarningThatNamesTheDeviceAndTheWayOut) {
  CpuLatencyRequest req(0, "/nonexistent/cpu_dma_latency");
  EXPECT_FALSE(req.obtained().held);
  EXPECT_NE(req.obtained().warning.find("/nonexistent/cpu_dma_latency"), std::string::npos) << req.obtained().warning;
  EXPECT_NE(req.obtained().warning.find("executive.cpu_latency_us: -1"), std::string::npos) << req.obtained().warning;
  CpuLatencyRequest none(-1, "/nonexistent/cpu_dma_latency");
  EXPECT_FALSE(none.obtained().held);
  EXPECT_TRUE(none.obtained().warning.empty());
}

TEST(Executive, AsFastAsPossibleMakesNoLatencyRequest) {
  std::atomic<bool> stop{false};
  auto sys = two_lags(1e-3);
  ExecutiveSettings s = settings(Mode::afap, 10);
  s.cpu_latency_us = 0;
  RunResult r = Executive(sys, s).run(stop);
  EXPECT_EQ(r.cpu_latency.requested_us, -1);
  EXPECT_FALSE(r.cpu_latency.held);
}

TEST(Executive, RejectsAPartitionInTwoWorkersOrNone) {
  auto sys = two_lags(1e-3);
  EXPECT_THROW(Executive(sys, settings(Mode::afap, 10, {{0, 1}, {1}})), std::invalid_argument);
  EXPECT_THROW(Executive(sys, settings(Mode::afap, 10, {{0}})), std::invalid_argument);
}

// A stateless partition that takes `spin` of the fake clock's time on chosen steps.
class Spinner final : public models::Subsystem {
 public:
  Spinner(std::set<std::int64_t> steps, double h_s, std::chrono::nanoseconds spin, testing::FakeClock& clock)
      : steps_(std::move(steps)), h_s_(h_s), spin_(spin), clock_(clock) {}
  std::string_view name() const override { return "spinner"; }
  std::span<const models::Port> states() const override { return {}; }
  std::span<const models::Port> inputs() const override { return {}; }
  std::span<const models::Port> outputs() const override { return {}; }
  bool has_direct_feedthrough() const override { return false; }
  void initial_state(std::span<double>) const override {}
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void outputs(double t, std::span<const double>, std::span<const double>, std::span<double>) const override {
    if (steps_.count(std::llround(t / h_s_))) clock_.advance(spin_.count());
  }

 private:
  std::set<std::int64_t> steps_;
  double h_s_;
  std::chrono::nanoseconds spin_;
  testing::FakeClock& clock_;
};

// 20 ms period, 30 ms spent on the chosen steps, on a fake clock: each such
// step overruns by half a period; a step that follows one starts 10 ms late
// and still meets its deadline. Everything is exact.
constexpr std::int64_t kMs = 1'000'000;
struct SpinnerRun {
  RunResult result;
  testing::FakeClock clock;
};
std::unique_ptr<SpinnerRun> run_spinner(std::set<std::int64_t> spin_steps, OverrunPolicy policy,
                                        std::uint64_t stop_after = 0, Pacing pacing = Pacing::sleep) {
  auto out = std::make_unique<SpinnerRun>();
  const double h = 20e-3;
  models::Model m;
  m.components.push_back(std::make_shared<Spinner>(std::move(spin_steps), h, std::chrono::milliseconds(30), out->clock));
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)), {{"spinner", {"euler", h}}},
                    Coupling::relaxed, h, {});
  ExecutiveSettings s = settings(Mode::realtime, 25);
  s.overrun_policy = policy;
  s.stop_after_n = stop_after;
  s.pacing = pacing;
  s.spin_margin_ns = 5 * kMs;
  s.clock = &out->clock;
  std::atomic<bool> stop{false};
  out->result = Executive(sys, s).run(stop);
  return out;
}

TEST(Executive, CountsEveryOverrunOfASpinningPartitionExactly) {
  const RunResult r = run_spinner({5, 12, 20}, OverrunPolicy::continue_late)->result;
  const WorkerResult& w = r.workers[0];
  EXPECT_EQ(w.overruns, 3u);
  EXPECT_EQ(w.longest_overrun_run, 1u);
  EXPECT_EQ(w.skipped_releases, 0u);
  EXPECT_EQ(w.execution.max_ns(), 30 * kMs);
  EXPECT_EQ(w.worst_turnaround_step, 5);  // the first of three equal ones
  EXPECT_EQ(w.worst_turnaround_ns, 30 * kMs);
  EXPECT_EQ(w.wake_latency.max_ns(), 10 * kMs);  // the steps after a spun one
  EXPECT_EQ(w.wake_latency.min_ns(), 0);
  EXPECT_EQ(r.end, RunResult::End::completed);
  EXPECT_NEAR(r.wall_time_s, 25 * 20e-3, 1e-9);  // continue: late steps catch up, the run keeps its length
  EXPECT_EQ(r.clock.source, "custom");  // the run's clock's own account, for the report
}

TEST(Executive, SkipPolicyDropsTheMissedReleasesAndCountsThem) {
  const RunResult r = run_spinner({5, 12}, OverrunPolicy::skip)->result;
  EXPECT_EQ(r.workers[0].overruns, 2u);
  EXPECT_EQ(r.workers[0].skipped_releases, 2u);  // one release missed per spun step
  EXPECT_EQ(r.steps_done, 25);
  EXPECT_EQ(r.workers[0].wake_latency.max_ns(), 0);  // after a skip the next release is on time
  // the skipped releases make the run last two periods longer
  EXPECT_NEAR(r.wall_time_s, 27 * 20e-3, 1e-9);
}

TEST(Executive, StopAfterPolicyEndsTheRunAndSaysWhy) {
  const RunResult r = run_spinner({5, 6, 7}, OverrunPolicy::stop_after, 2)->result;
  EXPECT_EQ(r.end, RunResult::End::overrun_limit);
  EXPECT_EQ(r.steps_done, 7);  // steps 0..6 done, the run ended after step 6
  EXPECT_NE(r.end_reason.find("2 consecutive overruns"), std::string::npos) << r.end_reason;
  EXPECT_NE(r.end_reason.find("step 6"), std::string::npos) << r.end_reason;
}

// The first steps of a run are warm-up, not steady state: stop_after does
// not judge them until a step meets its deadline (overruns still counted),
// nor beyond 100 ms of the run.
TEST(Executive, StopAfterPolicyDoesNotJudgeWarmUp) {
  RunResult r = run_spinner({0, 1, 2}, OverrunPolicy::stop_after, 2)->result;
  EXPECT_EQ(r.end, RunResult::End::completed) << r.end_reason;
  EXPECT_EQ(r.workers[0].overruns, 4u);  // steps 0-2 and step 3, which started 30 ms late
  r = run_spinner({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, OverrunPolicy::stop_after, 2)->result;
  EXPECT_EQ(r.end, RunResult::End::overrun_limit);
  EXPECT_EQ(r.steps_done, 6);  // step 5 is released at 100 ms: judged, six in a row
}

// Each pacing waits its own way for every release (the fake clock counts
// the calls), and all keep the same releases and overruns.
TEST(Executive, EachPacingWaitsItsOwnWay) {
  for (Pacing pacing : {Pacing::sleep, Pacing::spin, Pacing::hybrid}) {
    auto run = run_spinner({5, 12}, OverrunPolicy::continue_late, 0, pacing);
    EXPECT_EQ(run->result.workers[0].overruns, 2u) << to_string(pacing);
    const int releases = 25, end_of_run = 1;  // the run's last period is slept out
    EXPECT_EQ(run->clock.sleeps.load(), (pacing == Pacing::spin ? 0 : releases) + end_of_run) << to_string(pacing);
    EXPECT_EQ(run->clock.polls.load(), pacing == Pacing::sleep ? 0 : releases) << to_string(pacing);
  }
}

// A partition whose solution escapes to infinity at t = 1 s, beside a
// healthy one on another worker: the run ends there, saying which
// partition failed, when, and with which CVODE flag; the observers have
// seen every step before it.
TEST(Executive, ASolverFailureEndsTheRunNamingPartitionTimeAndFlag) {
  models::Model m;
  m.components = {std::make_shared<testing::FiniteEscape>(),
                  std::make_shared<models::FirstOrderLag>("lag", 0.5, 0.0)};
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)),
                    {{"escape", {"cvode_bdf", 0.05}}, {"lag", {"rk4", 0.01}}}, Coupling::relaxed, 0.05,
                    {{"lag.u", 1.0}});
  struct LastStep final : Observer {
    void on_step_end(std::int64_t k, const CoupledSystem&) override { last = k; }
    std::int64_t last = -1;
  } seen;
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, settings(Mode::afap, 40, {{0}, {1}}), {&seen}).run(stop);
  EXPECT_EQ(r.end, RunResult::End::solver_failed);
  EXPECT_LT(r.steps_done, 40);
  EXPECT_NEAR(r.sim_time_s, 1.0, 0.05 + 1e-9);
  EXPECT_NE(r.end_reason.find("partition 'escape'"), std::string::npos) << r.end_reason;
  EXPECT_NE(r.end_reason.find("at t = 0.95 s"), std::string::npos) << r.end_reason;
  EXPECT_NE(r.end_reason.find("(flag -"), std::string::npos) << r.end_reason;
  EXPECT_EQ(seen.last, r.steps_done - 1);
  EXPECT_EQ(r.outputs_step, r.steps_done - 1);  // no end-time outputs after a failure
  std::printf("end reason: %s\n", r.end_reason.c_str());
}

// A fixed-step solver does not fail by itself: RK4 on the same escape
// steps on to infinity and NaN. A value the step left non-finite ends the
// run through the solver-failure path all the same, naming the partition,
// the state, the step and the time; the observers saw only finite steps.
TEST(Executive, ADivergedStateEndsTheRunAsASolverFailureNamingTheState) {
  models::Model m;
  m.components = {std::make_shared<testing::FiniteEscape>(),
                  std::make_shared<models::FirstOrderLag>("lag", 0.5, 0.0)};
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)),
                    {{"escape", {"rk4", 0.05}}, {"lag", {"rk4", 0.01}}}, Coupling::relaxed, 0.05, {{"lag.u", 1.0}});
  struct Finite final : Observer {
    void on_step_end(std::int64_t k, const CoupledSystem& s) override {
      for (std::size_t i = 0; i < s.num_partitions(); ++i)
        for (double y : s.outputs(i, k)) all_finite = all_finite && std::isfinite(y);
      last = k;
    }
    bool all_finite = true;
    std::int64_t last = -1;
  } seen;
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, settings(Mode::afap, 100, {{0}, {1}}), {&seen}).run(stop);
  EXPECT_EQ(r.end, RunResult::End::solver_failed);
  EXPECT_GT(r.steps_done, 19);  // RK4 passes t = 1 before it overflows
  EXPECT_LT(r.steps_done, 100);
  const std::string step = "(step " + std::to_string(r.steps_done) + "): state 'escape.x' is ";
  EXPECT_NE(r.end_reason.find("solver failed in partition 'escape' at t = "), std::string::npos) << r.end_reason;
  EXPECT_NE(r.end_reason.find(step), std::string::npos) << r.end_reason;
  EXPECT_NE(r.end_reason.find("the integration diverged"), std::string::npos) << r.end_reason;
  EXPECT_TRUE(seen.all_finite);
  EXPECT_EQ(r.outputs_step, r.steps_done - 1);
}

// An output that is not finite from finite states (here NaN from t = 0.5 s
// on) ends the run at the step that computed it.
class NanOutputFrom final : public models::Subsystem {
 public:
  std::string_view name() const override { return "nan_out"; }
  std::span<const models::Port> states() const override { return states_; }
  std::span<const models::Port> inputs() const override { return {}; }
  std::span<const models::Port> outputs() const override { return outputs_; }
  bool has_direct_feedthrough() const override { return false; }
  void initial_state(std::span<double> x) const override { x[0] = 0.0; }
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double> dx) const override {
    dx[0] = 1.0;
  }
  void outputs(double t, std::span<const double> x, std::span<const double>, std::span<double> y) const override {
    y[0] = x[0];
    y[1] = t < 0.5 - 1e-9 ? 0.0 : std::nan("");
  }

 private:
  std::array<models::Port, 1> states_{{{"t", "s"}}};
  std::array<models::Port, 2> outputs_{{{"t", "s"}, {"ratio", "1"}}};
};

TEST(Executive, ANonFiniteOutputEndsTheRunAtTheStepThatComputedIt) {
  models::Model m;
  m.components = {std::make_shared<NanOutputFrom>()};
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)), {{"nan_out", {"euler", 0.1}}},
                    Coupling::relaxed, 0.1, {});
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, settings(Mode::afap, 10)).run(stop);
  EXPECT_EQ(r.end, RunResult::End::solver_failed);
  EXPECT_EQ(r.steps_done, 5);
  EXPECT_NE(r.end_reason.find("partition 'nan_out' at t = 0.5 s (step 5): output 'nan_out.ratio' is nan at t = 0.5 s"),
            std::string::npos)
      << r.end_reason;
}

}  // namespace
}  // namespace hilsim::executive
