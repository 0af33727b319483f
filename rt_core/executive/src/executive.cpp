#include "hilsim/executive/executive.hpp"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <sstream>
#include <thread>

namespace hilsim::executive {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{static_cast<time_t>(t_ns / kNsPerS), static_cast<long>(t_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

Executive::Executive(CoupledSystem& system, ExecutiveSettings settings,
                     std::vector<Observer*> observers)
    : system_(system), settings_(settings), observers_(std::move(observers)) {}

RunResult Executive::run(const std::atomic<bool>& stop) {
  RunResult result;
  result.partition_execution.resize(system_.num_partitions());
  std::thread t([&] { worker(stop, result); });
  t.join();
  return result;
}

void Executive::worker(const std::atomic<bool>& stop, RunResult& r) {
  r.rt = make_current_thread_realtime(settings_.rt);
  const bool realtime = settings_.mode == Mode::realtime;
  const auto period_ns = static_cast<std::int64_t>(
      std::llround(system_.communication_step_s() * kNsPerS / settings_.realtime_factor));
  std::uint64_t overrun_run = 0;
  std::int64_t worst_turnaround = -1;

  // Real time starts one period from now so that set-up costs do not land
  // in step 0.
  const std::int64_t t0 = now_ns() + (realtime ? period_ns : 0);
  for (std::int64_t k = 0; k < settings_.steps && r.end == RunResult::End::completed; ++k) {
    if (stop.load(std::memory_order_relaxed)) {
      r.end = RunResult::End::stopped;
      r.end_reason = "stopped by signal";
      break;
    }
    std::int64_t release = t0 + k * period_ns;
    std::int64_t wake;
    if (realtime) {
      sleep_until_ns(release);
      wake = now_ns();
    } else {
      wake = release = now_ns();
    }
    std::int64_t t_part = wake;
    for (std::size_t i = 0; i < system_.num_partitions() && r.end == RunResult::End::completed; ++i) {
      solvers::StepResult s = system_.step(i, k);
      std::int64_t t_done = now_ns();
      r.partition_execution[i].record(t_done - t_part);
      t_part = t_done;
      if (!s.ok) {
        std::ostringstream why;
        why << "solver failed in partition '" << system_.partition_name(i) << "' at t = "
            << static_cast<double>(k) * system_.communication_step_s() << " s: " << s.message
            << " (flag " << s.flag << ")";
        r.end = RunResult::End::solver_failed;
        r.end_reason = why.str();
      }
    }
    if (r.end != RunResult::End::completed) break;
    for (Observer* o : observers_) o->on_step_end(k, system_);
    const std::int64_t end = now_ns();
    if (realtime) r.worker.wake_latency.record(wake - release);
    r.worker.execution.record(end - wake);
    r.worker.turnaround.record(end - release);
    if (end - release > worst_turnaround) {
      worst_turnaround = end - release;
      r.worker.worst_turnaround_step = k;
    }
    if (realtime && end > release + period_ns) {
      ++r.worker.overruns;
      if (++overrun_run > r.worker.longest_overrun_run) r.worker.longest_overrun_run = overrun_run;
    } else {
      overrun_run = 0;
    }
    r.steps_done = k + 1;
  }
  // The last step's result is due at the end of its period: a real-time
  // run lasts as long as it simulates.
  if (realtime && r.end == RunResult::End::completed) sleep_until_ns(t0 + r.steps_done * period_ns);
  r.sim_time_s = static_cast<double>(r.steps_done) * system_.communication_step_s();
  r.wall_time_s = static_cast<double>(now_ns() - t0) / kNsPerS;
}

}  // namespace hilsim::executive
