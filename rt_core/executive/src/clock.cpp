#include "hilsim/executive/clock.hpp"

#include <time.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <sstream>

#include "hilsim/executive/environment_error.hpp"

#if defined(__x86_64__)
#include <x86intrin.h>
#endif

namespace hilsim::executive {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
// The TSC's rate is measured over this much of CLOCK_MONOTONIC: against the
// ~30 ns spread of a bracketed read on the host, a rate within a ppm or so
// (in UML, whose reads trap for ~18 us, within about a thousand).
constexpr std::int64_t kTscCalibrationNs = 20'000'000;

class MonotonicClock final : public Clock {
 public:
  explicit MonotonicClock(std::string reason = "") : reason_(std::move(reason)) {}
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
  ClockReport report() override { return {"CLOCK_MONOTONIC", reason_, 0.0, 0.0, 0.0, 0.0}; }

 private:
  std::string reason_;
};

#if defined(__x86_64__)
// A plain rdtsc (11 ns here), not the kernel's lfence + rdtsc (24 ns): the
// CPU may take it a few dozen cycles early, nanoseconds against the
// microseconds a step's timing resolves (bench/clock_cost).
struct Tsc {
  static std::uint64_t read() { return __rdtsc(); }
};
#endif

#if defined(__x86_64__)
std::string cpu_flags(const std::string& cpuinfo) {
  std::istringstream in(cpuinfo);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("flags", 0) == 0) return line.substr(line.find(':') + 1) + " ";
  return "";
}
#endif

}  // namespace

Clock& monotonic_clock() {
  static MonotonicClock clock;
  return clock;
}

const char* to_string(ClockChoice choice) {
  switch (choice) {
    case ClockChoice::automatic: return "auto";
    case ClockChoice::tsc: return "tsc";
    case ClockChoice::monotonic: return "monotonic";
  }
  return "?";
}

std::string tsc_unusable_reason(const std::string& cpuinfo) {
#if !defined(__x86_64__)
  (void)cpuinfo;
  return "the TSC is an x86-64 counter and this build is for another architecture";
#else
  const std::string flags = cpu_flags(cpuinfo);
  if (flags.empty()) return "/proc/cpuinfo has no flags line";
  for (const char* need : {"constant_tsc", "nonstop_tsc"})
    if (flags.find(std::string(" ") + need + " ") == std::string::npos)
      return std::string("the CPU does not report ") + need + " in /proc/cpuinfo";
  return "";
#endif
}

std::string read_cpuinfo() {
  std::ifstream in("/proc/cpuinfo");
  return {std::istreambuf_iterator<char>(in), {}};
}

std::unique_ptr<Clock> make_clock(ClockChoice choice, const std::string& cpuinfo) {
  if (choice == ClockChoice::monotonic) return std::make_unique<MonotonicClock>("executive.clock: monotonic");
  const std::string why_not = tsc_unusable_reason(cpuinfo);
#if defined(__x86_64__)
  if (why_not.empty())
    return std::make_unique<CounterClock<Tsc>>(
        monotonic_clock(), kTscCalibrationNs, "tsc",
        choice == ClockChoice::tsc ? "executive.clock: tsc" : "auto: the CPU reports constant_tsc and nonstop_tsc");
#endif
  if (choice == ClockChoice::tsc)
    throw EnvironmentError("executive.clock: tsc cannot be used here: " + why_not +
                           " (its rate could change with the CPU's frequency or stop in idle states); "
                           "use auto or monotonic");
  return std::make_unique<MonotonicClock>("auto: " + why_not);
}

}  // namespace hilsim::executive
