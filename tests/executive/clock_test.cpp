// The executive's clocks: a counter clock calibrated against a reference
// (judged exactly on the fake clock, with a counter whose rate the test
// sets), the choice between the TSC and CLOCK_MONOTONIC from the CPU's
// flags, and the real TSC clock against CLOCK_MONOTONIC.
#include <gtest/gtest.h>

#include <cmath>

#include "fake_clock.hpp"
#include "hilsim/executive/clock.hpp"
#include "hilsim/executive/environment_error.hpp"

namespace hilsim::executive {
namespace {

// A reference that counts how often it is read.
class CountingClock final : public Clock {
 public:
  std::int64_t now_ns() override {
    ++reads;
    return fake.now_ns();
  }
  void sleep_until_ns(std::int64_t t_ns) override { fake.sleep_until_ns(t_ns); }
  void poll_until_ns(std::int64_t t_ns) override { fake.poll_until_ns(t_ns); }

  testing::FakeClock fake;
  int reads = 0;
};

// A counter at 3 GHz of the reference's time, times (1 + skew) from the
// time the skew is set; each read takes a nanosecond.
struct FakeCounter {
  static inline CountingClock* reference = nullptr;
  static inline double skew = 0.0;
  static inline std::int64_t skew_from_ns = 0;
  static std::uint64_t read() {
    reference->fake.advance(1);
    const auto t = static_cast<double>(reference->fake.now_ns());
    const double skewed = t + skew * std::max(0.0, t - static_cast<double>(skew_from_ns));
    return static_cast<std::uint64_t>(std::llround(3.0 * skewed));
  }
};

class CounterClockTest : public ::testing::Test {
 protected:
  void SetUp() override {
    FakeCounter::reference = &reference;
    FakeCounter::skew = 0.0;
  }
  void skew_from_now(double skew) {
    FakeCounter::skew = skew;
    FakeCounter::skew_from_ns = reference.fake.now_ns();
  }
  CountingClock reference;
};

constexpr std::int64_t kWindowNs = 20'000'000;

TEST_F(CounterClockTest, CalibratesItsRateAgainstTheReferenceOverTheWindow) {
  CounterClock<FakeCounter> clock(reference, kWindowNs, "fake counter", "a test");
  const ClockReport r = clock.report();
  EXPECT_EQ(r.source, "fake counter");
  EXPECT_EQ(r.reason, "a test");
  EXPECT_NEAR(r.counter_hz, 3e9, 3e9 * 1e-6);
  EXPECT_NEAR(r.calibration_s, 0.020, 1e-6);
  EXPECT_NEAR(clock.now_ns(), reference.fake.now_ns(), 2);
}

TEST_F(CounterClockTest, ReadsItsTimeWithoutReadingTheReference) {
  CounterClock<FakeCounter> clock(reference, kWindowNs, "fake counter", "");
  const int before = reference.reads;
  std::int64_t last = clock.now_ns();
  for (int i = 0; i < 1000; ++i) {
    reference.fake.advance(50'000);  // a 50 us step
    const std::int64_t now = clock.now_ns();
    EXPECT_NEAR(now - last, 50'001, 2);
    last = now;
  }
  EXPECT_EQ(reference.reads, before);  // no system call on the stepping path
}

TEST_F(CounterClockTest, ReportsHowFarItDriftedFromTheReference) {
  CounterClock<FakeCounter> clock(reference, kWindowNs, "fake counter", "");
  skew_from_now(+1e-4);  // the counter runs 100 ppm fast from here on
  reference.fake.advance(1'000'000'000);
  const ClockReport r = clock.report();
  EXPECT_NEAR(r.checked_after_s, 1.0, 1e-6);
  EXPECT_NEAR(r.drift_s, 1e-4, 1e-7);
}

// 1000 ppm off either way, after 100 s of drift (100 ms): a sleep of 1 s
// wakes at its time on this clock, neither late by the drift (the counter
// fast) nor polling it out (the counter slow).
TEST_F(CounterClockTest, SleepWakesAtItsTimeOnThisClockWhicheverWayTheCounterDrifts) {
  for (const double skew : {-1e-3, +1e-3}) {
    CounterClock<FakeCounter> clock(reference, kWindowNs, "fake counter", "");
    skew_from_now(skew);
    reference.fake.advance(100'000'000'000);
    const std::int64_t drift = clock.now_ns() - reference.fake.now_ns();
    EXPECT_NEAR(drift, skew * 100e9, 1e6) << skew;
    const std::int64_t t = clock.now_ns() + 1'000'000'000;
    const int polls_before = reference.fake.polls.load();
    clock.sleep_until_ns(t);
    EXPECT_GE(clock.now_ns(), t) << skew;
    EXPECT_LT(clock.now_ns() - t, 1'100'000) << skew;  // at most the 1 s sleep's own 1 ms of drift, polled
    EXPECT_NEAR(reference.fake.now_ns(), t - drift, 1.1e6) << skew;  // slept on the reference to its time of t
    EXPECT_EQ(reference.fake.polls.load(), polls_before) << skew;    // and polled this clock, not the reference
    FakeCounter::skew = 0.0;
  }
}

constexpr const char* kWithBoth =
    "processor\t: 0\nflags\t\t: fpu tsc msr constant_tsc rep_good nopl nonstop_tsc cpuid\n";

TEST(TscChoice, NeedsConstantAndNonstopTsc) {
#if defined(__x86_64__)
  EXPECT_EQ(tsc_unusable_reason(kWithBoth), "");
  EXPECT_EQ(tsc_unusable_reason("flags\t: fpu tsc constant_tsc cpuid\n"),
            "the CPU does not report nonstop_tsc in /proc/cpuinfo");
  EXPECT_EQ(tsc_unusable_reason("flags\t: fpu tsc nonstop_tsc\n"),
            "the CPU does not report constant_tsc in /proc/cpuinfo");
  // A flag's name inside another's is not the flag.
  EXPECT_NE(tsc_unusable_reason("flags\t: xconstant_tsc nonstop_tscx\n"), "");
  EXPECT_EQ(tsc_unusable_reason("processor\t: 0\n"), "/proc/cpuinfo has no flags line");
#else
  EXPECT_NE(tsc_unusable_reason(kWithBoth), "");
#endif
}

TEST(TscChoice, AutoFallsBackToMonotonicAndTscIsRefusedWhereTheCpuCannotKeepIt) {
  const std::string without = "flags\t: fpu tsc constant_tsc\n";
  EXPECT_EQ(make_clock(ClockChoice::automatic, without)->report().source, "CLOCK_MONOTONIC");
  EXPECT_EQ(make_clock(ClockChoice::automatic, without)->report().reason, "auto: " + tsc_unusable_reason(without));
  try {
    make_clock(ClockChoice::tsc, without);
    FAIL() << "tsc accepted without nonstop_tsc";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("executive.clock: tsc cannot be used here: " + tsc_unusable_reason(without)),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(make_clock(ClockChoice::monotonic, kWithBoth)->report().source, "CLOCK_MONOTONIC");
#if defined(__x86_64__)
  EXPECT_EQ(make_clock(ClockChoice::automatic, kWithBoth)->report().source, "tsc");
#endif
}

// The real TSC, where this CPU keeps one: it never runs backwards, tells
// CLOCK_MONOTONIC's time (to within what a rate calibrated over 20 ms can
// drift in 50 ms, bounded far above it), and sleeps to its own time.
TEST(TscClock, TellsMonotonicTimeOnThisMachine) {
  if (!tsc_unusable_reason(read_cpuinfo()).empty()) GTEST_SKIP() << tsc_unusable_reason(read_cpuinfo());
  auto clock = make_clock(ClockChoice::tsc);
  EXPECT_GT(clock->report().counter_hz, 1e8);
  std::int64_t last = clock->now_ns();
  for (int i = 0; i < 100000; ++i) {
    const std::int64_t now = clock->now_ns();
    ASSERT_GE(now, last);
    last = now;
  }
  const std::int64_t t = clock->now_ns() + 50'000'000;
  clock->sleep_until_ns(t);
  EXPECT_GE(clock->now_ns(), t);
  EXPECT_LT(std::abs(clock->now_ns() - monotonic_clock().now_ns()), 1'000'000);
  EXPECT_LT(std::abs(clock->report().drift_s), 1e-3);
}

}  // namespace
}  // namespace hilsim::executive
