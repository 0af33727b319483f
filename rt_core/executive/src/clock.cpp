#include "hilsim/executive/clock.hpp"

#include <time.h>

#include <cerrno>

#include "hilsim/executive/cpu_relax.hpp"

namespace hilsim::executive {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

class MonotonicClock final : public Clock {
 public:
  std::int64_t now_ns() override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
  }
  void sleep_until_ns(std::int64_t t_ns) override {
    const timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  void poll_until_ns(std::int64_t t_ns) override {
    while (now_ns() < t_ns) cpu_relax();
  }
};

}  // namespace

Clock& monotonic_clock() {
  static MonotonicClock clock;
  return clock;
}

}  // namespace hilsim::executive
