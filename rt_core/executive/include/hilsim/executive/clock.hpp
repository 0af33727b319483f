// The executive's time base: the TSC where the CPU keeps it at a constant
// rate (no system call to read it), CLOCK_MONOTONIC otherwise or on request
// (make_clock() picks one; monotonic_clock()), a clock of their own for tests that
// must judge pacing and overrun policies exactly, or for runs paced by
// something else. Workers call it in their periodic path: an implementation
// must not allocate, take locks or do I/O (sleep_until_ns may block in the
// kernel; that is its job).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "hilsim/executive/cpu_relax.hpp"

namespace hilsim::executive {

// What a run's clock says of itself, for the report: which clock, why, and
// for a counter clock its calibrated rate and how far it had drifted from
// its reference clock when the run ended.
struct ClockReport {
  std::string source;  // "tsc", "CLOCK_MONOTONIC", or a test's own
  std::string reason;  // why this one was taken
  double counter_hz = 0.0;        // counter clocks: the calibrated rate
  double calibration_s = 0.0;     // ... over this long a window of the reference clock
  double checked_after_s = 0.0;   // ... checked this long after its calibration
  double drift_s = 0.0;           // ... its time minus the reference's then
};

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  // Returns at or after t_ns, giving up the CPU until then.
  virtual void sleep_until_ns(std::int64_t t_ns) = 0;
  // Returns at or after t_ns, holding the CPU (polling).
  virtual void poll_until_ns(std::int64_t t_ns) = 0;
  // Off the periodic path (at the end of a run): it may read other clocks.
  virtual ClockReport report() { return {"custom", "", 0.0, 0.0, 0.0, 0.0}; }
};

// CLOCK_MONOTONIC: clock_nanosleep(TIMER_ABSTIME) to sleep, a pause loop to poll.
Clock& monotonic_clock();

// A free-running counter's ticks read as the nanoseconds of a reference
// clock (CLOCK_MONOTONIC for the TSC): ns = origin + (ticks - origin
// ticks) * ns per tick, the rate measured against the reference over
// `window_ns` when it is made. Reading it costs what reading the counter
// costs: no system call, where the reference's read may trap (about 18 us a
// clock_gettime in User-Mode Linux against 12 ns a rdtsc). Sleeping goes to
// the reference, at the time the reference has when this clock reaches
// t_ns (the drift the rate's error has built up is measured there, at each
// sleep), then polls the rest, so that sleep_until_ns returns at or after
// t_ns on this clock, neither late by the drift nor spinning it out.
// Counter::read() returns the ticks; a test gives a counter of its own.
template <typename Counter>
class CounterClock final : public Clock {
 public:
  CounterClock(Clock& reference, std::int64_t window_ns, std::string source, std::string reason)
      : reference_(reference), source_(std::move(source)), reason_(std::move(reason)) {
    const Sample a = sample();
    reference_.sleep_until_ns(a.ns + window_ns);
    const Sample b = sample();
    ns_per_tick_ = static_cast<double>(b.ns - a.ns) / static_cast<double>(b.ticks - a.ticks);
    origin_ = b;
    window_ns_ = b.ns - a.ns;
  }
  std::int64_t now_ns() override { return to_ns(Counter::read()); }
  void sleep_until_ns(std::int64_t t_ns) override {
    const std::int64_t ahead_ns = now_ns() - reference_.now_ns();
    reference_.sleep_until_ns(t_ns - ahead_ns);
    poll_until_ns(t_ns);
  }
  void poll_until_ns(std::int64_t t_ns) override {
    while (now_ns() < t_ns) cpu_relax();
  }
  ClockReport report() override {
    const Sample s = sample();
    const std::int64_t ours = to_ns(s.ticks);
    return {source_, reason_, 1e9 / ns_per_tick_, static_cast<double>(window_ns_) * 1e-9,
            static_cast<double>(s.ns - origin_.ns) * 1e-9, static_cast<double>(ours - s.ns) * 1e-9};
  }

 private:
  struct Sample {
    std::uint64_t ticks;
    std::int64_t ns;
  };
  // Through a signed difference: one conversion instruction to double.
  std::int64_t to_ns(std::uint64_t ticks) const {
    return origin_.ns + static_cast<std::int64_t>(static_cast<double>(static_cast<std::int64_t>(ticks - origin_.ticks)) * ns_per_tick_);
  }
  // The counter read between two reads of the reference, paired with their
  // midpoint: of a few tries, the one with the two reads closest together
  // (the least disturbed by an interrupt or, in UML, a trap).
  Sample sample() {
    Sample best{0, 0};
    std::int64_t best_spread = INT64_MAX;
    for (int i = 0; i < 5; ++i) {
      const std::int64_t before = reference_.now_ns();
      const std::uint64_t ticks = Counter::read();
      const std::int64_t after = reference_.now_ns();
      if (after - before < best_spread) {
        best_spread = after - before;
        best = {ticks, before + (after - before) / 2};
      }
    }
    return best;
  }

  Clock& reference_;
  std::string source_, reason_;
  Sample origin_{0, 0};
  double ns_per_tick_ = 1.0;
  std::int64_t window_ns_ = 0;
};

// executive.clock: auto takes the TSC where the CPU says it ticks at a
// constant rate through every power state (constant_tsc and nonstop_tsc
// in /proc/cpuinfo, x86-64), else CLOCK_MONOTONIC.
enum class ClockChoice { automatic, tsc, monotonic };
const char* to_string(ClockChoice choice);  // "auto", "tsc", "monotonic"

// Why the TSC cannot serve as this run's clock here; empty when it can.
// `cpuinfo` is /proc/cpuinfo's text (a parameter for tests).
std::string tsc_unusable_reason(const std::string& cpuinfo);

// /proc/cpuinfo's text ("" where it cannot be read).
std::string read_cpuinfo();

// The clock a run uses for `choice` on a CPU described by `cpuinfo`: a TSC
// clock (calibrated over 20 ms against CLOCK_MONOTONIC) or CLOCK_MONOTONIC,
// with the reason in its report. tsc where the CPU cannot keep it:
// EnvironmentError naming the missing flag.
std::unique_ptr<Clock> make_clock(ClockChoice choice, const std::string& cpuinfo = read_cpuinfo());

}  // namespace hilsim::executive
