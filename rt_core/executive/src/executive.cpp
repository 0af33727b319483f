#include "hilsim/executive/executive.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <sstream>
#include <stdexcept>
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

float to_us(std::int64_t ns) { return static_cast<float>(static_cast<double>(ns) / 1e3); }

}  // namespace

const char* to_string(Mode mode) { return mode == Mode::realtime ? "realtime" : "afap"; }

const char* to_string(OverrunPolicy policy) {
  switch (policy) {
    case OverrunPolicy::continue_late: return "continue";
    case OverrunPolicy::skip: return "skip";
    case OverrunPolicy::stop_after: return "stop_after";
  }
  return "?";
}

WorkerSetup one_worker_for_all(std::size_t num_partitions, RtRequest rt) {
  WorkerSetup all{rt, {}};
  for (std::size_t i = 0; i < num_partitions; ++i) all.partitions.push_back(i);
  return all;
}

Executive::Executive(CoupledSystem& system, ExecutiveSettings settings, std::vector<Observer*> observers)
    : system_(system), settings_(std::move(settings)), observers_(std::move(observers)) {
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
  overruns_live_ = std::vector<std::atomic<std::uint64_t>>(settings_.workers.size());
}

std::uint64_t Executive::overruns() const {
  std::uint64_t n = 0;
  for (const auto& o : overruns_live_) n += o.load(std::memory_order_relaxed);
  return n;
}

void Executive::end_run(RunResult& r, RunResult::End end, std::string reason) {
  // The first reason wins; the others were caused by it.
  if (end_claimed_.fetch_add(1) == 0) {
    r.end = end;
    r.end_reason = std::move(reason);
  }
  abort_.store(true);
}

RunResult Executive::run(const std::atomic<bool>& stop, const std::function<void(const Progress&)>& progress) {
  RunResult result;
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
      const std::int64_t end = now_ns();
      std::int64_t seen = end_ns_.load();
      while (seen < end && !end_ns_.compare_exchange_weak(seen, end)) {
      }
      std::lock_guard<std::mutex> lock(done_mutex_);
      ++workers_done_;
      done_cv_.notify_all();
    });

  // Start all workers together, one period after the last finished its
  // set-up, so that set-up costs do not land in step 0.
  while (ready_.load() < threads.size()) std::this_thread::sleep_for(std::chrono::microseconds(100));
  const std::int64_t t0 = now_ns() + (settings_.mode == Mode::realtime ? period_ns_ : 0);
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
                static_cast<double>(now_ns() - t0) / kNsPerS, overruns});
      lock.lock();
    }
  }
  for (auto& t : threads) t.join();

  // A step is done when every partition has published and integrated it;
  // a failed step published its outputs but did not integrate.
  result.steps_done = std::min(std::max<std::int64_t>(system_.published_step() + 1, 0), failed_step_.load());
  result.sim_time_s = static_cast<double>(result.steps_done) * system_.communication_step_s();
  result.wall_time_s = static_cast<double>(end_ns_.load() - t0) / kNsPerS;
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
  const std::int64_t t0 = t0_ns_.load(std::memory_order_acquire);

  const bool realtime = settings_.mode == Mode::realtime;
  std::uint64_t overrun_run = 0;
  std::int64_t worst_turnaround = -1;
  std::int64_t release_offset = 0;  // releases skipped so far (skip policy)
  StepProbe* const probe = settings_.probe;
  std::vector<std::int64_t> partition_ns(setup.partitions.size());  // this step's, for the probe

  for (std::int64_t k = 0; k < settings_.steps; ++k) {
    if (abort_.load(std::memory_order_relaxed)) break;
    if (stop.load(std::memory_order_relaxed)) {
      end_run(r, RunResult::End::stopped, "stopped by signal");
      break;
    }
    std::int64_t release = t0 + (k + release_offset) * period_ns_;
    std::int64_t wake;
    if (realtime) {
      sleep_until_ns(release);
      wake = now_ns();
    } else {
      wake = release = now_ns();
    }
    std::int64_t t_part = wake;
    for (std::size_t j = 0; j < setup.partitions.size(); ++j) {
      const std::size_t i = setup.partitions[j];
      const StepOutcome step = system_.step(i, k, &abort_);
      if (step.aborted) return;  // another worker ended the run
      std::int64_t t_done = now_ns();
      partition_ns[j] = t_done - t_part;
      r.partition_execution[i].record(t_done - t_part);
      if (realtime) r.partition_turnaround[i].record(t_done - release);
      t_part = t_done;
      if (!step.solver.ok) {
        std::int64_t expected = failed_step_.load();
        while (k < expected && !failed_step_.compare_exchange_weak(expected, k)) {
        }
        std::ostringstream why;
        why << "solver failed in partition '" << system_.partition_name(i) << "' at t = "
            << static_cast<double>(k) * system_.communication_step_s() << " s: " << step.solver.message
            << " (flag " << step.solver.flag << ")";
        end_run(r, RunResult::End::solver_failed, why.str());
        return;
      }
    }
    if (probe) probe->on_partitions_stepped(w, k, system_);
    if (w == 0 && !observers_.empty()) {
      if (!system_.wait_all_published(k, &abort_)) return;
      for (Observer* o : observers_) o->on_step_end(k, system_);
    }
    const std::int64_t end = now_ns();
    if (realtime) me.wake_latency.record(wake - release);
    me.execution.record(end - wake);
    me.turnaround.record(end - release);
    if (!me.steps.empty()) me.steps[static_cast<std::size_t>(k)] = {to_us(wake - release), to_us(end - wake), to_us(end - release)};
    if (end - release > worst_turnaround) {
      worst_turnaround = end - release;
      me.worst_turnaround_step = k;
    }
    const bool overrun = realtime && end > release + period_ns_;
    if (probe) probe->on_step_timed(w, k, {wake - release, end - wake, end - release, overrun, partition_ns});
    if (!overrun) {
      overrun_run = 0;
      continue;
    }
    ++me.overruns;
    overruns_live_[w].fetch_add(1, std::memory_order_relaxed);
    me.longest_overrun_run = std::max(me.longest_overrun_run, ++overrun_run);
    if (settings_.overrun_policy == OverrunPolicy::skip) {
      // Next release: the first one not yet past.
      const std::int64_t next = (end - t0 + period_ns_ - 1) / period_ns_;
      const std::int64_t missed = next - (k + 1 + release_offset);
      if (missed > 0) {
        release_offset += missed;
        me.skipped_releases += static_cast<std::uint64_t>(missed);
      }
    } else if (settings_.overrun_policy == OverrunPolicy::stop_after && overrun_run >= settings_.stop_after_n) {
      end_run(r, RunResult::End::overrun_limit,
              std::to_string(overrun_run) + " consecutive overruns on worker " + std::to_string(w) +
                  " (limit " + std::to_string(settings_.stop_after_n) + ") ending at step " + std::to_string(k));
      return;
    }
  }
  // The last step's result is due at the end of its period: a real-time run
  // lasts as long as it simulates (plus any releases it skipped).
  if (realtime && !abort_.load()) sleep_until_ns(t0 + (settings_.steps + release_offset) * period_ns_);
}

}  // namespace hilsim::executive
