// The execution: paces a CoupledSystem against CLOCK_MONOTONIC on one
// pinned worker thread per core in use. Release k of every worker is due at
// t0 + k*T/factor; a worker waits for it (sleeping with
// clock_nanosleep(TIMER_ABSTIME), polling the clock, or both: Pacing),
// steps its partitions in order, and records wake latency, execution time,
// turnaround and overrun. Worker 0 also notifies the observers once all
// partitions have published step k; a StepProbe (the logger) sees every
// worker's step on that worker. As-fast-as-possible mode runs the same
// steps without sleeping, so both modes give bit-identical outputs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hilsim/executive/clock.hpp"
#include "hilsim/executive/coupling.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/executive/timing_stats.hpp"

namespace hilsim::executive {

// lockstep: as fast as possible, but a StepGate (the CAN bridge waiting for
// the controller's answer to a tick) may hold every worker before a step.
enum class Mode { realtime, afap, lockstep };
// The name used in configs and reports: "realtime", "afap", "lockstep".
const char* to_string(Mode mode);
// Every mode, in the order the configuration reference and --mode list them.
inline constexpr Mode kModes[] = {Mode::realtime, Mode::afap, Mode::lockstep};
// The mode whose to_string is `name`; throws std::invalid_argument for another name.
Mode mode_named(std::string_view name);

// What a worker does when a step ends after its deadline.
enum class OverrunPolicy {
  continue_late,  // run the next steps late until caught up (keeps every release)
  skip,           // drop the releases already missed, count them
  stop_after,     // end the run after `stop_after_n` consecutive overruns
};

// The name used in configs and reports: "continue", "skip", "stop_after".
const char* to_string(OverrunPolicy policy);

// How a worker waits for its next release.
enum class Pacing {
  sleep,   // clock_nanosleep to the release: the CPU is free between steps
  spin,    // poll the clock: wakes within the clock's resolution, holds the CPU
  hybrid,  // sleep until spin_margin before the release, then poll
};

// The name used in configs and reports: "sleep", "spin", "hybrid".
const char* to_string(Pacing pacing);

struct WorkerSetup {
  RtRequest rt;                        // CPU, priority, memory lock
  std::vector<std::size_t> partitions; // indices into the CoupledSystem, in run order
};

// One worker that runs partitions 0 .. n-1 in order: the default layout.
WorkerSetup one_worker_for_all(std::size_t num_partitions, RtRequest rt);

class StepProbe;

// What a lock-step run waits on before some steps: something outside the
// run that must answer first (the controller's commands for a CAN tick).
// Every worker asks before each step it starts, so that all partitions see
// what the gate let in from the same step on.
class StepGate {
 public:
  virtual ~StepGate() = default;
  // Whether step k waits at all: cheap, asked before every step.
  virtual bool gates(std::int64_t k) const = 0;
  // Returns once step k may start (true), or when the gate cannot open
  // (false: failure() says why) or `abort` is set. It may block: a
  // lock-step worker has no deadline.
  virtual bool wait_open(std::int64_t k, const std::atomic<bool>& abort) = 0;
  virtual std::string failure() const = 0;
};

struct ExecutiveSettings {
  Mode mode = Mode::realtime;
  double realtime_factor = 1.0;  // simulated s per wall s; < 1 slows down
  std::int64_t steps = 0;        // communication steps to run
  std::vector<WorkerSetup> workers;  // empty: one_worker_for_all, unpinned, SCHED_OTHER
  OverrunPolicy overrun_policy = OverrunPolicy::continue_late;
  std::uint64_t stop_after_n = 0;
  Pacing pacing = Pacing::sleep;
  std::int64_t spin_margin_ns = 0;   // hybrid: how long before a release the polling starts
  // PM QoS CPU latency held for a real-time run (/dev/cpu_dma_latency), us;
  // -1 leaves the machine's idle states alone.
  int cpu_latency_us = -1;
  bool record_step_timing = true;    // keep each step's figures for plots
  Clock* clock = nullptr;            // not owned; null: monotonic_clock() (hilsim: make_clock)
  std::vector<StepProbe*> probes;    // not owned; each sees every step of every worker
  StepGate* gate = nullptr;          // not owned; lockstep only
};

// Reads values at the end of each step, on worker 0: it must not allocate,
// block or do I/O (copy into buffers sized before the run).
class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_step_end(std::int64_t k, const CoupledSystem& system) = 0;
};

// What worker `w` measured in its step k, for a StepProbe.
struct StepRecord {
  std::int64_t wake_latency_ns, execution_ns, turnaround_ns;
  bool overrun;
  std::span<const std::int64_t> partition_execution_ns;  // its partitions, in run order
};

// Sees every step on the worker thread that ran it, so each worker is the
// single producer of what it hands on: it must be wait-free (push into a
// preallocated ring), never allocate, block or do I/O. What
// on_partitions_stepped costs counts in the worker's execution time.
class StepProbe {
 public:
  virtual ~StepProbe() = default;
  // Worker `w` has stepped its partitions in step k: their y_k are readable.
  virtual void on_partitions_stepped(std::size_t w, std::int64_t k, const CoupledSystem& system) = 0;
  // ... and has measured the step, observers included.
  virtual void on_step_timed(std::size_t w, std::int64_t k, const StepRecord& record) = 0;
};

// One step as a worker saw it, for the plot of execution time over the run.
struct StepTiming {
  float wake_latency_us, execution_us, turnaround_us;
};

struct WorkerResult {
  RtObtained rt;
  std::vector<std::size_t> partitions;
  DurationStats wake_latency, execution, turnaround;
  std::uint64_t overruns = 0;
  std::uint64_t longest_overrun_run = 0;
  std::uint64_t skipped_releases = 0;
  std::int64_t worst_turnaround_step = -1;
  std::int64_t worst_turnaround_ns = 0;
  std::vector<StepTiming> steps;  // sized before the run when recorded
};

struct RunResult {
  CpuLatencyObtained cpu_latency;
  std::vector<std::string> warnings;  // pacing hazards (pacing_hazards), for the report
  ClockReport clock;                  // the clock's own account, taken after the workers ended
  std::int64_t steps_done = 0;
  // The latest step whose outputs every partition has published: steps_done
  // when the run ended cleanly (completed or stopped: y at its end time,
  // published after the last step), else steps_done - 1.
  std::int64_t outputs_step = -1;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  // terminated: a partition's model asked to end the run (FMI's
  // terminateSimulation); like a stop, every partition ends before the same step.
  // gate_failed: a lock-step gate could not open (a silent controller).
  enum class End { completed, stopped, terminated, overrun_limit, solver_failed, gate_failed } end = End::completed;
  std::string end_reason;  // what ended it, for the report
  std::vector<WorkerResult> workers;
  // Per partition: its own execution time, and its turnaround (end of its
  // step since the release); its wake latency is its worker's.
  std::vector<DurationStats> partition_execution, partition_turnaround;
};

// A snapshot for a status line, taken off the real-time path.
struct Progress {
  double sim_time_s, wall_time_s;
  std::uint64_t overruns;
};

// What would stall the machine or the workers with these settings on this
// machine, each with the change that avoids it: every usable CPU carrying a
// polling SCHED_FIFO worker (nothing else could run), or real-time
// throttling (sched_rt_runtime_us) stopping a polling worker for the rest
// of each throttling period. Empty when nothing would.
std::vector<std::string> pacing_hazards(const ExecutiveSettings& settings, std::int64_t period_ns,
                                        const MachineContext& machine, int usable_cpus);

class Executive {
 public:
  // Throws std::invalid_argument if a partition is in no worker or in two.
  Executive(CoupledSystem& system, ExecutiveSettings settings, std::vector<Observer*> observers = {});

  // Runs the workers and blocks until the run ends (once: an Executive and
  // its CoupledSystem serve one run): all steps done, `stop`
  // set (checked every step), the overrun limit, or a solver failure.
  // `progress`, if given, is called about every 250 ms from this thread.
  RunResult run(const std::atomic<bool>& stop, const std::function<void(const Progress&)>& progress = {});

  // Overruns of all workers so far; any thread may ask during run().
  std::uint64_t overruns() const;

  // pacing_hazards() of this run on this machine, known before it starts.
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  // Where a worker's releases stand: its start, the releases its skip
  // policy dropped, its current run of overruns, whether it has met a
  // deadline yet (warm-up is over).
  struct Pace {
    std::int64_t t0;
    std::int64_t skipped = 0;
    std::uint64_t late_in_a_row = 0;
    bool warmed_up = false;
  };

  // The periodic loop of worker w, and its pieces: step its partitions
  // (false: the run ended), record the step's timing, apply the overrun
  // policy to a late step (false: the policy ended the run).
  void worker(std::size_t w, const std::atomic<bool>& stop, RunResult& result);
  bool step_partitions(std::size_t w, std::int64_t k, std::int64_t release, std::int64_t wake,
                       std::span<std::int64_t> partition_ns, RunResult& r);
  void record_step(WorkerResult& me, std::int64_t k, std::int64_t release, std::int64_t wake, std::int64_t end) const;
  bool after_overrun(std::size_t w, std::int64_t k, std::int64_t release, std::int64_t end, Pace& pace, RunResult& r);
  void end_run(RunResult& r, RunResult::End end, std::string reason);
  // Why partition i's step k failed: the solver's message, or the value it left NaN or infinite.
  std::string failure_reason(std::size_t i, std::int64_t k, const StepOutcome& step) const;
  void wait_for_release(std::int64_t release_ns) const;
  // Whether worker w, about to start step k, ends here because of `stop`.
  // The first to see a stop (a signal, or a model asking to end the run)
  // fixes the step every worker stops before: k, or after every step
  // another worker has started, whichever is later.
  void claim_stop(std::size_t w, std::int64_t k, RunResult& r);
  bool stops_before(std::size_t w, std::int64_t k, const std::atomic<bool>& stop, RunResult& r);

  CoupledSystem& system_;
  ExecutiveSettings settings_;
  std::vector<Observer*> observers_;
  Clock& clock_;
  std::int64_t period_ns_ = 0;
  std::vector<std::string> warnings_;
  // Set-up handshake: workers report ready, then all start from t0_ns_.
  std::atomic<std::size_t> ready_{0};
  std::atomic<std::int64_t> t0_ns_{0};
  std::atomic<bool> abort_{false};
  std::mutex end_mutex_;  // end_run only
  bool end_claimed_ = false;
  std::atomic<std::int64_t> failed_step_{INT64_MAX};  // first step a solver failed
  // The stop protocol (stops_before): the step each worker last started, and
  // the first step no worker runs once a stop is claimed.
  struct alignas(64) Announced {  // one cache line each: every worker stores its own every step
    std::atomic<std::int64_t> value{-1};
  };
  std::vector<Announced> started_;
  std::atomic<bool> stopping_{false};
  // The first partition whose model asked to end the run, and at which step.
  std::atomic<std::size_t> terminated_by_{SIZE_MAX};
  std::atomic<std::int64_t> terminated_at_{INT64_MAX};
  std::atomic<std::int64_t> stop_at_{INT64_MAX};
  std::vector<std::atomic<std::uint64_t>> overruns_live_;  // for progress
  // When the last worker finished (the run's wall time ends there, not when
  // the main thread notices), and a signal for the status loop.
  std::atomic<std::int64_t> end_ns_{0};
  std::mutex done_mutex_;
  std::condition_variable done_cv_;
  std::size_t workers_done_ = 0;
};

}  // namespace hilsim::executive
