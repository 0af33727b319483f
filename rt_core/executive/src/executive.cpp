#include "hilsim/executive/executive.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "hilsim/executive/cpu_relax.hpp"

namespace hilsim::executive {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kStartLeadNs = 5'000'000;
// The stop_after policy does not judge warm-up (cold caches, first page
// touches): a worker's steps before its first one on time, within this
// much of the run's start. Its overruns are still counted.
constexpr std::int64_t kWarmUpNs = 100'000'000;

float to_us(std::int64_t ns) { return static_cast<float>(static_cast<double>(ns) / 1e3); }

}  // namespace

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::realtime: return "realtime";
    case Mode::afap: return "afap";
    case Mode::lockstep: return "lockstep";
  }
  return "?";
}

Mode mode_named(std::string_view name) {
  for (Mode m : kModes)
    if (name == to_string(m)) return m;
  throw std::invalid_argument("no mode '" + std::string(name) + "'");
}

const char* to_string(OverrunPolicy policy) {
  switch (policy) {
    case OverrunPolicy::continue_late: return "continue";
    case OverrunPolicy::skip: return "skip";
    case OverrunPolicy::stop_after: return "stop_after";
  }
  return "?";
}

const char* to_string(Pacing pacing) {
  switch (pacing) {
    case Pacing::sleep: return "sleep";
    case Pacing::spin: return "spin";
    case Pacing::hybrid: return "hybrid";
  }
  return "?";
}

std::vector<std::string> pacing_hazards(const ExecutiveSettings& s, std::int64_t period_ns,
                                        const MachineContext& machine, int usable_cpus) {
  std::vector<std::string> out;
  if (s.mode != Mode::realtime || s.pacing == Pacing::sleep) return out;
  // A worker polls for the whole period (spin), or for its margin (hybrid:
  // all of it when the margin is not shorter than the period).
  const bool polls_all_period = s.pacing == Pacing::spin || s.spin_margin_ns >= period_ns;
  std::vector<int> pinned;
  int fifo_pollers = 0, unpinned = 0;
  for (const auto& w : s.workers) {
    if (w.rt.priority <= 0) continue;
    ++fifo_pollers;
    if (w.rt.core < 0) ++unpinned;
    else if (std::find(pinned.begin(), pinned.end(), w.rt.core) == pinned.end()) pinned.push_back(w.rt.core);
  }
  if (fifo_pollers == 0) return out;
  const std::string what = std::string("executive.pacing: ") + to_string(s.pacing);
  if (polls_all_period && static_cast<int>(pinned.size()) + unpinned >= usable_cpus)
    out.push_back(what + " puts a polling SCHED_FIFO worker on every CPU this process may use (" +
                  std::to_string(usable_cpus) + "): the rest of the system (the logger, the CAN I/O thread, "
                  "the kernel's own threads) runs only when real-time throttling stops a worker. Leave one CPU "
                  "without a worker (executive.workers), or use executive.pacing: sleep");
  if (machine.rt_runtime_us >= 0 && machine.rt_period_us > 0 && machine.rt_runtime_us < machine.rt_period_us) {
    const double duty = polls_all_period ? 1.0 : static_cast<double>(s.spin_margin_ns) / static_cast<double>(period_ns);
    const double budget = static_cast<double>(machine.rt_runtime_us) / static_cast<double>(machine.rt_period_us);
    const double wall_s = static_cast<double>(s.steps) * static_cast<double>(period_ns) / 1e9;
    if (duty >= budget && wall_s * 1e6 > static_cast<double>(machine.rt_runtime_us)) {
      std::ostringstream msg;
      msg << what << ": real-time throttling (kernel.sched_rt_runtime_us = " << machine.rt_runtime_us << " of "
          << machine.rt_period_us << ") will stop each polling worker for "
          << (machine.rt_period_us - machine.rt_runtime_us) / 1000 << " ms of every " << machine.rt_period_us / 1000
          << " ms: run `sysctl -w kernel.sched_rt_runtime_us=-1` for the run (and keep one CPU without a worker), "
             "or use executive.pacing: sleep";
      out.push_back(msg.str());
    }
  }
  return out;
}

WorkerSetup one_worker_for_all(std::size_t num_partitions, RtRequest rt) {
  WorkerSetup all{rt, {}};
  for (std::size_t i = 0; i < num_partitions; ++i) all.partitions.push_back(i);
  return all;
}

Executive::Executive(CoupledSystem& system, ExecutiveSettings settings, std::vector<Observer*> observers)
    : system_(system),
      settings_(std::move(settings)),
      observers_(std::move(observers)),
      clock_(settings_.clock ? *settings_.clock : monotonic_clock()) {
  if (settings_.workers.empty()) settings_.workers.push_back(one_worker_for_all(system_.num_partitions(), {-1, 0, false}));
  std::vector<int> seen(system_.num_partitions(), 0);
  for (const auto& w : settings_.workers)
    for (std::size_t i : w.partitions) {
      if (i >= seen.size()) throw std::invalid_argument("worker lists a partition that does not exist");
      ++seen[i];
    }
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (seen[i] != 1)
      throw std::invalid_argument("partition '" + system_.partition_name(i) + "' is in " +
                                  std::to_string(seen[i]) + " workers, expected exactly one");
  period_ns_ = std::llround(system_.communication_step_s() * kNsPerS / settings_.realtime_factor);
  // Only a polling real-time run has hazards: no /proc reads for the rest.
  if (settings_.mode == Mode::realtime && settings_.pacing != Pacing::sleep)
    warnings_ = pacing_hazards(settings_, period_ns_, read_machine_context(), usable_cpu_count());
  overruns_live_ = std::vector<std::atomic<std::uint64_t>>(settings_.workers.size());
  started_ = std::vector<Announced>(settings_.workers.size());
}

std::uint64_t Executive::overruns() const {
  std::uint64_t n = 0;
  for (const auto& o : overruns_live_) n += o.load(std::memory_order_relaxed);
  return n;
}

void Executive::end_run(RunResult& r, RunResult::End end, std::string reason) {
  // The first reason wins, the others were caused by it; but a failure in
  // the steps a stop still runs is the run's end, not the stop. Only the
  // ending path takes this lock.
  {
    std::lock_guard<std::mutex> lock(end_mutex_);
    if (!end_claimed_ || (r.end == RunResult::End::stopped && end != RunResult::End::stopped)) {
      r.end = end;
      r.end_reason = std::move(reason);
      end_claimed_ = true;
    }
  }
  if (end != RunResult::End::stopped && end != RunResult::End::terminated) abort_.store(true);
}

void Executive::claim_stop(std::size_t w, std::int64_t k, RunResult& r) {
  bool expected = false;
  if (!stopping_.compare_exchange_strong(expected, true)) return;
  std::int64_t at = k;
  for (std::size_t v = 0; v < started_.size(); ++v)
    if (v != w) at = std::max(at, started_[v].value.load() + 1);
  stop_at_.store(at);
  const std::size_t by = terminated_by_.load();
  if (by == SIZE_MAX) {
    end_run(r, RunResult::End::stopped, "stopped by signal");
    return;
  }
  std::ostringstream why;
  why << "the model of partition '" << system_.partition_name(by) << "' asked to end the run at t = "
      << static_cast<double>(terminated_at_.load() + 1) * system_.communication_step_s() << " s";
  end_run(r, RunResult::End::terminated, why.str());
}

bool Executive::stops_before(std::size_t w, std::int64_t k, const std::atomic<bool>& stop, RunResult& r) {
  // A stop ends every worker before the same step, so that each partition's
  // figures count the same steps (a worker may be a step ahead of another
  // when the signal lands). Each worker announces the step it is about to
  // run; the first to see the signal sets stopping_ and then stops before
  // its own step or after every step another worker announced, whichever
  // is later. A worker that announces after that sees stopping_ (all
  // sequentially consistent) and waits for the verdict, which comes without
  // waiting on anyone. Workers run every step before it: they depend only
  // on each other's earlier steps.
  started_[w].value.store(k);
  if (stop.load(std::memory_order_relaxed) || terminated_by_.load(std::memory_order_relaxed) != SIZE_MAX)
    claim_stop(w, k, r);
  if (!stopping_.load()) return false;
  std::int64_t at = INT64_MAX;
  spin_then_yield_until([&] { return (at = stop_at_.load()) != INT64_MAX; });  // the claimant may share this CPU
  return k >= at;
}

void Executive::wait_for_release(std::int64_t release_ns) const {
  switch (settings_.pacing) {
    case Pacing::sleep: clock_.sleep_until_ns(release_ns); return;
    case Pacing::hybrid: clock_.sleep_until_ns(release_ns - settings_.spin_margin_ns); [[fallthrough]];
    case Pacing::spin: clock_.poll_until_ns(release_ns); return;
  }
}

RunResult Executive::run(const std::atomic<bool>& stop, const std::function<void(const Progress&)>& progress) {
  RunResult result;
  // Held from before the workers start until the last one has finished.
  const CpuLatencyRequest latency(settings_.mode == Mode::realtime ? settings_.cpu_latency_us : -1);
  result.cpu_latency = latency.obtained();
  result.warnings = warnings_;
  result.partition_execution.resize(system_.num_partitions());
  result.partition_turnaround.resize(system_.num_partitions());
  result.workers.resize(settings_.workers.size());
  for (std::size_t w = 0; w < settings_.workers.size(); ++w) {
    result.workers[w].partitions = settings_.workers[w].partitions;
    if (settings_.record_step_timing) result.workers[w].steps.resize(static_cast<std::size_t>(settings_.steps));
  }
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < settings_.workers.size(); ++w)
    threads.emplace_back([this, w, &stop, &result] {
      worker(w, stop, result);
      // Off the periodic path: the worker is done.
      const std::int64_t end = clock_.now_ns();
      std::int64_t seen = end_ns_.load();
      while (seen < end && !end_ns_.compare_exchange_weak(seen, end)) {
      }
      std::lock_guard<std::mutex> lock(done_mutex_);
      ++workers_done_;
      done_cv_.notify_all();
    });

  // Start all workers together once the last has finished its set-up, far
  // enough ahead (at least kStartLeadNs) that every worker is woken from the
  // start handshake and waiting for release 0 when it comes: with a release
  // one short period ahead, the first steps woke 300-500 us late.
  while (ready_.load() < threads.size()) std::this_thread::sleep_for(std::chrono::microseconds(100));
  const std::int64_t t0 = clock_.now_ns() + (settings_.mode == Mode::realtime ? std::max(period_ns_, kStartLeadNs) : 0);
  t0_ns_.store(t0, std::memory_order_release);
  t0_ns_.notify_all();

  if (progress) {
    const std::int64_t last = settings_.steps - 1;
    std::unique_lock<std::mutex> lock(done_mutex_);
    while (!abort_.load() && system_.published_step() < last && !stop.load()) {
      if (done_cv_.wait_for(lock, std::chrono::milliseconds(250), [&] { return workers_done_ == threads.size(); }))
        break;
      const std::uint64_t overruns = this->overruns();
      lock.unlock();  // a finishing worker must not wait for the status line
      progress({static_cast<double>(std::max<std::int64_t>(system_.published_step() + 1, 0)) *
                    system_.communication_step_s(),
                static_cast<double>(clock_.now_ns() - t0) / kNsPerS, overruns});
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();

  // A step is done when every partition has published and integrated it;
  // a failed step published its outputs but did not integrate.
  result.steps_done = std::min(std::max<std::int64_t>(system_.published_step() + 1, 0), failed_step_.load());
  // The outputs at the end time: every partition has integrated to t_N, so
  // one thread publishes y_N in run order (no worker waits any more).
  result.outputs_step = result.steps_done - 1;
  if (!abort_.load()) {
    for (std::size_t i = 0; i < system_.num_partitions(); ++i) system_.publish_end(i, result.steps_done);
    result.outputs_step = result.steps_done;
  }
  result.sim_time_s = static_cast<double>(result.steps_done) * system_.communication_step_s();
  result.wall_time_s = static_cast<double>(end_ns_.load() - t0) / kNsPerS;
  result.clock = clock_.report();
  return result;
}

void Executive::worker(std::size_t w, const std::atomic<bool>& stop, RunResult& r) {
  const WorkerSetup& setup = settings_.workers[w];
  WorkerResult& me = r.workers[w];
  me.rt = make_current_thread_realtime(setup.rt);
  ready_.fetch_add(1);
  // Block (futex), never spin, until the start time is set: a SCHED_FIFO
  // thread spinning here would starve the SCHED_OTHER main thread that
  // sets it, and every first release would be late by the time the kernel
  // takes to run it anyway (seen: ~40 ms).
  t0_ns_.wait(0, std::memory_order_acquire);
  Pace pace{t0_ns_.load(std::memory_order_acquire)};
  const bool realtime = settings_.mode == Mode::realtime;
  std::vector<std::int64_t> partition_ns(setup.partitions.size());  // this step's, for the probe

  for (std::int64_t k = 0; k < settings_.steps; ++k) {
    if (abort_.load(std::memory_order_relaxed) || stops_before(w, k, stop, r)) break;
    if (settings_.gate && settings_.gate->gates(k) && !settings_.gate->wait_open(k, abort_)) {
      if (!abort_.load()) end_run(r, RunResult::End::gate_failed, settings_.gate->failure());
      return;
    }
    std::int64_t release = pace.t0 + (k + pace.skipped) * period_ns_;
    if (realtime) wait_for_release(release);
    const std::int64_t wake = clock_.now_ns();
    if (!realtime) release = wake;
    if (!step_partitions(w, k, release, wake, partition_ns, r)) return;
    if (w == 0 && !observers_.empty()) {
      if (!system_.wait_all_published(k, &abort_)) return;
      for (Observer* o : observers_) o->on_step_end(k, system_);
    }
    const std::int64_t end = clock_.now_ns();
    const bool overrun = realtime && end > release + period_ns_;
    record_step(me, k, release, wake, end);
    for (StepProbe* p : settings_.probes) p->on_step_timed(w, k, {wake - release, end - wake, end - release, overrun, partition_ns});
    if (!overrun) {
      pace.late_in_a_row = 0;
      pace.warmed_up = true;
    } else if (!after_overrun(w, k, release, end, pace, r)) {
      return;
    }
  }
  // The last step's result is due at the end of its period: a real-time run
  // lasts as long as it simulates (plus any releases it skipped).
  if (realtime && !abort_.load() && !stopping_.load())
    clock_.sleep_until_ns(pace.t0 + (settings_.steps + pace.skipped) * period_ns_);
}

// Off the periodic path: the run ends here.
std::string Executive::failure_reason(std::size_t i, std::int64_t k, const StepOutcome& step) const {
  const double h = system_.communication_step_s();
  const double t = static_cast<double>(k) * h;
  std::ostringstream why;
  why << "solver failed in partition '" << system_.partition_name(i) << "' at t = " << t << " s (step " << k << "): ";
  const NonFinite& bad = step.non_finite;
  if (bad.kind == NonFinite::Kind::none) {
    why << step.solver.message << " (flag " << step.solver.flag << ")";
    return why.str();
  }
  const models::Subsystem& sys = system_.partition_system(i);
  if (bad.kind == NonFinite::Kind::output)
    why << "output '" << sys.outputs()[bad.index].name << "' is " << bad.value << " at t = " << t << " s";
  else
    why << "state '" << sys.states()[bad.index].name << "' is " << bad.value << " after the step to t = "
        << static_cast<double>(k + 1) * h << " s";
  why << ": the integration diverged (a shorter solver.step_s, or an implicit method: linearly_implicit_euler, "
         "cvode_bdf); the outputs are written up to the last step every partition completed";
  return why.str();
}

bool Executive::step_partitions(std::size_t w, std::int64_t k, std::int64_t release, std::int64_t wake,
                                std::span<std::int64_t> partition_ns, RunResult& r) {
  const WorkerSetup& setup = settings_.workers[w];
  const bool realtime = settings_.mode == Mode::realtime;
  std::int64_t t_part = wake;
  for (std::size_t j = 0; j < setup.partitions.size(); ++j) {
    const std::size_t i = setup.partitions[j];
    const StepOutcome step = system_.step(i, k, &abort_);
    if (step.aborted) return false;  // another worker ended the run
    const std::int64_t t_done = clock_.now_ns();
    partition_ns[j] = t_done - t_part;
    r.partition_execution[i].record(t_done - t_part);
    if (realtime) r.partition_turnaround[i].record(t_done - release);
    t_part = t_done;
    if (!step.solver.ok) {
      std::int64_t expected = failed_step_.load();
      while (k < expected && !failed_step_.compare_exchange_weak(expected, k)) {
      }
      end_run(r, RunResult::End::solver_failed, failure_reason(i, k, step));
      return false;
    }
    if (step.solver.terminated) {
      // Every partition still runs this step; the stop protocol ends all
      // before the next one any worker has not started.
      std::size_t none = SIZE_MAX;
      if (terminated_by_.compare_exchange_strong(none, i)) {
        terminated_at_.store(k);
        claim_stop(w, k + 1, r);
      }
    }
  }
  for (StepProbe* p : settings_.probes) p->on_partitions_stepped(w, k, system_);
  return true;
}

void Executive::record_step(WorkerResult& me, std::int64_t k, std::int64_t release, std::int64_t wake,
                            std::int64_t end) const {
  if (settings_.mode == Mode::realtime) me.wake_latency.record(wake - release);
  me.execution.record(end - wake);
  me.turnaround.record(end - release);
  if (!me.steps.empty())
    me.steps[static_cast<std::size_t>(k)] = {to_us(wake - release), to_us(end - wake), to_us(end - release)};
  if (me.worst_turnaround_step < 0 || end - release > me.worst_turnaround_ns) {
    me.worst_turnaround_ns = end - release;
    me.worst_turnaround_step = k;
  }
}

bool Executive::after_overrun(std::size_t w, std::int64_t k, std::int64_t release, std::int64_t end, Pace& pace,
                              RunResult& r) {
  WorkerResult& me = r.workers[w];
  ++me.overruns;
  overruns_live_[w].fetch_add(1, std::memory_order_relaxed);
  me.longest_overrun_run = std::max(me.longest_overrun_run, ++pace.late_in_a_row);
  switch (settings_.overrun_policy) {
    case OverrunPolicy::continue_late: return true;
    case OverrunPolicy::skip: {
      // Next release: the first one not yet past.
      const std::int64_t next = (end - pace.t0 + period_ns_ - 1) / period_ns_;
      const std::int64_t missed = next - (k + 1 + pace.skipped);
      if (missed > 0) {
        pace.skipped += missed;
        me.skipped_releases += static_cast<std::uint64_t>(missed);
      }
      return true;
    }
    case OverrunPolicy::stop_after:
      if (pace.late_in_a_row < settings_.stop_after_n || !(pace.warmed_up || release - pace.t0 >= kWarmUpNs))
        return true;
      end_run(r, RunResult::End::overrun_limit,
              std::to_string(pace.late_in_a_row) + " consecutive overruns on worker " + std::to_string(w) + " (limit " +
                  std::to_string(settings_.stop_after_n) + ") ending at step " + std::to_string(k));
      return false;
  }
  return true;
}

}  // namespace hilsim::executive
