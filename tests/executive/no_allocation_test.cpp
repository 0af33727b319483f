// The periodic path allocates nothing: every operator new in this test
// binary is counted, and the count must not move between two steps late in
// a run with two workers.

// The replacement new takes memory from malloc, which the library's
// operator delete returns with free: matched, though GCC cannot see it.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "engine_test_cell.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/logger/lcm_logger.hpp"
#include "two_lags_exact.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

namespace hilsim::executive {
namespace {

class AllocationProbe final : public Observer {
 public:
  AllocationProbe(std::int64_t first, std::int64_t last) : first_(first), last_(last) {}
  void on_step_end(std::int64_t k, const CoupledSystem&) override {
    if (k == first_) at_first = g_allocations.load();
    if (k == last_) at_last = g_allocations.load();
  }
  long at_first = -1, at_last = -2;

 private:
  std::int64_t first_, last_;
};

TEST(NoAllocation, PeriodicPathAllocatesNothingAfterStart) {
  for (Coupling coupling : {Coupling::relaxed, Coupling::strict}) {
    for (Mode mode : {Mode::afap, Mode::realtime}) {
      for (InputHold hold : {InputHold::zero, InputHold::first}) {
      models::Model m = testing::two_lags_model(0.5);
      CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)),
                        {{"lag1", {"rk4", 5e-4}}, {"lag2", {"euler", 1e-4}}}, coupling, 1e-3, {{"lag1.u", 1.0}},
                        hold);
      ExecutiveSettings s;
      s.mode = mode;
      s.steps = 300;
      s.workers = {{{-1, 0, false}, {0}}, {{-1, 0, false}, {1}}};
      AllocationProbe probe(10, 299);
      std::atomic<bool> stop{false};
      RunResult r = Executive(sys, s, {&probe}).run(stop);
      ASSERT_EQ(r.steps_done, 300);
      EXPECT_GE(probe.at_first, 0);
      EXPECT_EQ(probe.at_last, probe.at_first) << "allocations inside the periodic path";
      }
    }
  }
}

// The logger's push path: a worker copies each step's outputs and timing
// into its rings, and once they are full counts the drops, with no
// allocation either way (the logger thread, which does allocate, is not
// started here: its drain would land in the count).
TEST(NoAllocation, LoggingFromTheWorkersAllocatesNothing) {
  models::Model m = testing::two_lags_model(0.5);
  CoupledSystem sys(models::assemble(m, models::one_partition_per_component(m)),
                    {{"lag1", {"rk4", 5e-4}}, {"lag2", {"rk4", 5e-4}}}, Coupling::relaxed, 1e-3, {{"lag1.u", 1.0}});
  ExecutiveSettings s;
  s.mode = Mode::afap;
  s.steps = 300;
  s.workers = {{{-1, 0, false}, {0}}, {{-1, 0, false}, {1}}};
  char dir[] = "/tmp/hilsim_noalloc_XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  logger::LoggerSettings ls;
  ls.url = logger::resolve_url("", dir);
  ls.ring_capacity = 100;  // steps 10..99 push, 100..299 drop
  {
    logger::LcmLogger log(sys, s.workers, {}, ls);
    s.probes = {&log};
    AllocationProbe probe(10, 299);
    std::atomic<bool> stop{false};
    RunResult r = Executive(sys, s, {&probe}).run(stop);
    ASSERT_EQ(r.steps_done, 300);
    EXPECT_EQ(probe.at_last, probe.at_first) << "allocations in the logger's push path";
    log.stop(r.steps_done);
    EXPECT_EQ(log.stats().channels.at(0).dropped, 200u);
  }
  std::filesystem::remove_all(dir);
}

// The engine: every component's derivatives, outputs, event indicators and
// discrete updates (several events per cylinder in these 400 steps), the
// averaged exchange between partitions, and each solver: RK4 and Euler
// with event location, the linearly implicit method's Jacobians and LU,
// CVODE's steps, root returns and re-initialisations.
class EngineNoAllocation : public ::testing::TestWithParam<const char*> {};

TEST_P(EngineNoAllocation, TheEnginePartitionsAllocateNothingWhileStepping) {
  for (bool monolithic : {false, true}) {
    testing::EngineTestCell cell(
        {.config = "configs/engine_2500rpm.yaml", .monolithic = monolithic, .solver = {GetParam(), 50e-6}});
    ExecutiveSettings s;
    s.mode = Mode::afap;
    s.steps = 400;
    const std::size_t n = cell.system().num_partitions();
    if (n == 1) {
      s.workers = {{{-1, 0, false}, {0}}};
    } else {
      s.workers = {{{-1, 0, false}, {0, 1}}, {{-1, 0, false}, {2, 3, 4}}};
    }
    AllocationProbe probe(20, 399);
    std::atomic<bool> stop{false};
    RunResult r = Executive(cell.system(), s, {&probe}).run(stop);
    ASSERT_EQ(r.steps_done, 400);
    std::uint64_t events = 0;
    for (std::size_t i = 0; i < n; ++i) events += cell.system().solver_stats(i).events_located;
    EXPECT_GT(events, 8u);
    EXPECT_EQ(probe.at_last, probe.at_first) << (monolithic ? "monolithic" : "partitioned");
  }
}
INSTANTIATE_TEST_SUITE_P(Solvers, EngineNoAllocation,
                         ::testing::Values("rk4", "euler", "linearly_implicit_euler", "cvode_bdf", "cvode_adams"),
                         [](const auto& info) { return std::string(info.param); });

}  // namespace
}  // namespace hilsim::executive
