// The execution: paces a CoupledSystem against CLOCK_MONOTONIC and measures
// every communication step. Release k is due at t0 + k*T/factor; the worker
// sleeps to it with clock_nanosleep(TIMER_ABSTIME), runs its partitions,
// notifies the observers, and records wake latency, execution time,
// turnaround and overrun. As-fast-as-possible mode runs the same steps
// without sleeping, so both modes give the same numbers.
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/timing_stats.hpp"

namespace hilsim::executive {

enum class Mode { realtime, afap };

struct ExecutiveSettings {
  Mode mode = Mode::realtime;
  double realtime_factor = 1.0;  // simulated s per wall s; < 1 slows down
  std::int64_t steps = 0;        // communication steps to run
  RtRequest rt;                  // the worker's core, priority, memory lock
};

// Reads values at the end of each step, on the worker thread: it must not
// allocate, block or do I/O (copy into buffers sized before the run).
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_step_end(std::int64_t k, const CoupledSystem& system) = 0;
};

struct PeriodTiming {
  DurationStats wake_latency, execution, turnaround;
  std::uint64_t overruns = 0;
  std::uint64_t longest_overrun_run = 0;
  std::int64_t worst_turnaround_step = -1;
};

struct RunResult {
  std::int64_t steps_done = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  enum class End { completed, stopped, solver_failed } end = End::completed;
  std::string end_reason;             // what stopped it, for the report
  PeriodTiming worker;                // the whole period of the worker
  std::vector<DurationStats> partition_execution;  // per partition
  RtObtained rt;
};

class Executive {
 public:
  Executive(CoupledSystem& system, ExecutiveSettings settings,
            std::vector<Observer*> observers = {});

  // Runs on a new worker thread and blocks until the run ends: all steps
  // done, `stop` set (checked every step), or a solver failure.
  RunResult run(const std::atomic<bool>& stop);

 private:
  void worker(const std::atomic<bool>& stop, RunResult& result);

  CoupledSystem& system_;
  ExecutiveSettings settings_;
  std::vector<Observer*> observers_;
};

}  // namespace hilsim::executive
