#include "hilsim/executive/executive.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "two_lags_exact.hpp"

namespace hilsim::executive {
namespace {

CoupledSystem two_lags(double h) {
  models::Model m = testing::two_lags_model(0.5);
  return CoupledSystem(models::assemble(m, models::one_partition_per_component(m)),
                       {{"lag1", {"rk4", h / 2}}, {"lag2", {"rk4", h / 2}}}, Coupling::relaxed, h,
                       {{"lag1.u", 1.0}});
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

TEST(Executive, RealTimeAndAsFastAsPossibleGiveBitIdenticalOutputs) {
  const std::int64_t steps = 200;
  std::atomic<bool> stop{false};
  auto rt_sys = two_lags(1e-3);
  Recorder rt_rec(steps);
  Executive(rt_sys, {Mode::realtime, 1.0, steps, {-1, 0, false}}, {&rt_rec}).run(stop);
  auto af_sys = two_lags(1e-3);
  Recorder af_rec(steps);
  RunResult af = Executive(af_sys, {Mode::afap, 1.0, steps, {-1, 0, false}}, {&af_rec}).run(stop);
  ASSERT_EQ(rt_rec.values.size(), 2u * steps);
  EXPECT_EQ(rt_rec.values, af_rec.values);
  EXPECT_EQ(af.steps_done, steps);
  EXPECT_EQ(af.worker.execution.count(), static_cast<std::uint64_t>(steps));
}

TEST(Executive, RealTimePacesToTheWallClock) {
  std::atomic<bool> stop{false};
  auto sys = two_lags(2e-3);
  auto t0 = std::chrono::steady_clock::now();
  // factor 0.5: 0.1 s simulated take 0.2 s of wall time
  RunResult r = Executive(sys, {Mode::realtime, 0.5, 50, {-1, 0, false}}).run(stop);
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(wall, 0.2);
  EXPECT_GE(r.wall_time_s, 0.199);
  EXPECT_EQ(r.worker.wake_latency.count(), 50u);
}

TEST(Executive, StopFlagEndsTheRunEarly) {
  std::atomic<bool> stop{true};
  auto sys = two_lags(1e-3);
  RunResult r = Executive(sys, {Mode::afap, 1.0, 100, {-1, 0, false}}).run(stop);
  EXPECT_EQ(r.end, RunResult::End::stopped);
  EXPECT_EQ(r.steps_done, 0);
}

// A stateless partition that busy-waits `spin` of wall time on chosen steps.
class Spinner final : public models::Subsystem {
 public:
  Spinner(std::set<std::int64_t> steps, double h_s, std::chrono::nanoseconds spin)
      : steps_(std::move(steps)), h_s_(h_s), spin_(spin) {}
  std::string_view name() const override { return "spinner"; }
  std::span<const models::Port> states() const override { return {}; }
  std::span<const models::Port> inputs() const override { return {}; }
  std::span<const models::Port> outputs() const override { return {}; }
  bool has_direct_feedthrough() const override { return false; }
  void initial_state(std::span<double>) const override {}
  void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
  void outputs(double t, std::span<const double>, std::span<const double>, std::span<double>) const override {
    if (!steps_.count(std::llround(t / h_s_))) return;
    auto until = std::chrono::steady_clock::now() + spin_;
    while (std::chrono::steady_clock::now() < until) {
    }
  }

 private:
  std::set<std::int64_t> steps_;
  double h_s_;
  std::chrono::nanoseconds spin_;
};

TEST(Executive, CountsEveryOverrunOfASpinningPartitionExactly) {
  // 20 ms period, 30 ms spin on three steps: each spun step overruns, the
  // step after it starts 10 ms late and still meets its deadline.
  const double h = 20e-3;
  models::Model m;
  m.components.push_back(std::make_shared<Spinner>(std::set<std::int64_t>{5, 12, 20}, h,
                                                   std::chrono::milliseconds(30)));
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)), {{"spinner", {"euler", h}}},
                    Coupling::relaxed, h, {});
  std::atomic<bool> stop{false};
  RunResult r = Executive(sys, {Mode::realtime, 1.0, 25, {-1, 0, false}}).run(stop);
  EXPECT_EQ(r.worker.overruns, 3u);
  EXPECT_EQ(r.worker.longest_overrun_run, 1u);
  EXPECT_GE(r.worker.execution.max_ns(), 30'000'000);
}

}  // namespace
}  // namespace hilsim::executive
