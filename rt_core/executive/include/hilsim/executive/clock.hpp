// The executive's time base: CLOCK_MONOTONIC in production
// (monotonic_clock()), a clock of their own for tests that must judge
// pacing and overrun policies exactly, or for runs paced by something else.
// Workers call it in their periodic path: an implementation must not
// allocate, take locks or do I/O (sleep_until_ns may block in the kernel;
// that is its job).
#pragma once

#include <cstdint>

namespace hilsim::executive {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t now_ns() = 0;
  // Returns at or after t_ns, giving up the CPU until then.
  virtual void sleep_until_ns(std::int64_t t_ns) = 0;
  // Returns at or after t_ns, holding the CPU (polling).
  virtual void poll_until_ns(std::int64_t t_ns) = 0;
};

// CLOCK_MONOTONIC: clock_nanosleep(TIMER_ABSTIME) to sleep, a pause loop to poll.
Clock& monotonic_clock();

}  // namespace hilsim::executive
