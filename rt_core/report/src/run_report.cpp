#include "hilsim/report/run_report.hpp"

#include "hilsim/executive/output_file.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace hilsim::report {

namespace {

using nlohmann::json;

json solver_json(const solvers::SolverStats& s) {
  return {{"steps", s.steps},
          {"rhs_evaluations", s.rhs_evaluations},
          {"jacobian_evaluations", s.jacobian_evaluations},
          {"jacobians_reused", s.jacobians_reused},
          {"jacobian_pattern_growths", s.jacobian_pattern_growths},
          {"events_located", s.events_located},
          {"restarts", s.restarts},
          {"events_without_restart", s.events_without_restart},
          {"error_test_failures", s.error_test_failures},
          {"convergence_failures", s.convergence_failures},
          {"min_step_s", s.min_step_s},
          {"mean_step_s", s.mean_step_s()},
          {"max_step_s", s.max_step_s}};
}

const char* end_name(executive::RunResult::End e) {
  switch (e) {
    case executive::RunResult::End::completed: return "completed";
    case executive::RunResult::End::stopped: return "stopped";
    case executive::RunResult::End::terminated: return "terminated";
    case executive::RunResult::End::overrun_limit: return "overrun_limit";
    case executive::RunResult::End::solver_failed: return "solver_failed";
    case executive::RunResult::End::gate_failed: return "lockstep_failed";
  }
  return "?";
}

// How the summary says it.
const char* end_text(executive::RunResult::End e) {
  switch (e) {
    case executive::RunResult::End::completed: return "Run completed";
    case executive::RunResult::End::stopped: return "Run stopped";
    case executive::RunResult::End::terminated: return "Run ended by the model";
    case executive::RunResult::End::overrun_limit: return "Run stopped at the overrun limit";
    case executive::RunResult::End::solver_failed: return "Run failed";
    case executive::RunResult::End::gate_failed: return "Run failed in lock-step";
  }
  return "?";
}

// The step whose outputs are the latest complete ones.
std::int64_t last_step(const RunRecord& r) { return r.result.outputs_step; }

void row(std::ostream& out, const char* label, const executive::DurationStats& s) {
  auto us = [](double ns) { return ns / 1000.0; };
  out << "  " << std::left << std::setw(14) << label << std::right << std::fixed << std::setprecision(1)
      << std::setw(9) << us(static_cast<double>(s.min_ns())) << std::setw(9) << us(s.mean_ns())
      << std::setw(9) << us(static_cast<double>(s.percentile_ns(0.5)))
      << std::setw(9) << us(static_cast<double>(s.percentile_ns(0.99)))
      << std::setw(9) << us(static_cast<double>(s.percentile_ns(0.999)))
      << std::setw(9) << us(static_cast<double>(s.max_ns())) << "\n";
}


// What a partition's parts said while running (their message logs), then
// what they note about the run, one line each.
std::vector<std::string> partition_messages(const models::Subsystem& partition) {
  std::vector<const models::Subsystem*> parts;
  partition.parts(parts);
  std::vector<std::string> lines;
  for (const models::Subsystem* part : parts) {
    const std::string name(part->name());
    if (const models::MessageLog* log = part->message_log()) {
      for (std::size_t i = 0; i < log->published(); ++i) {
        const models::MessageLog::Message& m = (*log)[i];
        std::ostringstream line;
        line << name << ": " << models::MessageLog::status_name(m.status)
             << (m.category[0] ? std::string(" [") + m.category + "]" : "") << " at t = " << m.t_s << " s: " << m.text;
        lines.push_back(line.str());
      }
      if (log->dropped())
        lines.push_back(name + ": " + std::to_string(log->dropped()) + " more messages, not kept (" +
                        std::to_string(models::MessageLog::kCapacity) + " are)");
    }
    part->run_notes(lines);
  }
  return lines;
}

// "clock: tsc at 2994.351 MHz (why), +0.8 us from CLOCK_MONOTONIC after 2.104 s (0.38 ppm)"
void print_clock(std::ostream& out, const executive::ClockReport& c) {
  out << "  clock: " << c.source;
  if (c.counter_hz > 0) out << " at " << std::setprecision(3) << c.counter_hz / 1e6 << " MHz";
  if (!c.reason.empty()) out << " (" << c.reason << ")";
  if (c.counter_hz > 0) {
    out << ", " << std::showpos << std::setprecision(1) << c.drift_s * 1e6 << std::noshowpos
        << " us from CLOCK_MONOTONIC after " << std::setprecision(3) << c.checked_after_s << " s";
    if (c.checked_after_s > 0) out << " (" << std::setprecision(2) << c.drift_s / c.checked_after_s * 1e6 << " ppm)";
  }
  out << std::setprecision(3) << "\n";
}

}  // namespace

json to_json(const RunRecord& r) {
  const auto& c = r.config;
  const auto& res = r.result;
  json parts = json::array();
  for (std::size_t i = 0; i < r.system.num_partitions(); ++i) {
    const auto& sys = r.system.partition_system(i);
    json outputs = json::object();
    if (last_step(r) >= 0) {
      auto y = r.system.outputs(i, last_step(r));
      for (std::size_t j = 0; j < y.size(); ++j)
        outputs[sys.outputs()[j].name] = {{"value", y[j]}, {"unit", sys.outputs()[j].unit}};
    }
    parts.push_back({{"name", r.system.partition_name(i)},
                     {"messages", partition_messages(sys)},
                     {"solver", c.partitions[i].solver.method},
                     {"solver_step_s", c.partitions[i].solver.step_s},
                     {"solver_settings",
                      {{"rtol", c.partitions[i].solver.rtol},
                       {"atol", c.partitions[i].solver.atol},
                       {"max_order", c.partitions[i].solver.max_order},
                       {"max_steps", c.partitions[i].solver.max_steps},
                       {"jacobian_refresh", c.partitions[i].solver.jacobian_refresh}}},
                     {"states", sys.num_states()},
                     {"inputs", sys.num_inputs()},
                     {"outputs_count", sys.num_outputs()},
                     {"event_indicators", sys.num_event_indicators()},
                     {"execution", executive::to_json(res.partition_execution[i])},
                     {"turnaround", executive::to_json(res.partition_turnaround[i])},
                     {"solver_stats", solver_json(r.system.solver_stats(i))},
                     {"final_outputs", outputs}});
  }
  json workers = json::array();
  for (const auto& w : res.workers) {
    json names = json::array();
    for (std::size_t i : w.partitions) names.push_back(r.system.partition_name(i));
    workers.push_back({{"core", w.rt.core},
                       {"partitions", names},
                       {"policy", w.rt.policy},
                       {"priority", w.rt.priority},
                       {"memory_locked", w.rt.memory_locked},
                       {"warnings", w.rt.warnings},
                       {"wake_latency", executive::to_json(w.wake_latency)},
                       {"execution", executive::to_json(w.execution)},
                       {"turnaround", executive::to_json(w.turnaround)},
                       {"overruns", w.overruns},
                       {"longest_overrun_run", w.longest_overrun_run},
                       {"skipped_releases", w.skipped_releases},
                       {"worst_turnaround_step", w.worst_turnaround_step}});
  }
  json j = {
      {"config", c.file},
      {"model", {{"name", c.model_name}, {"layout", c.layout}, {"parameters", c.parameters_file}}},
      {"mode", executive::to_string(c.executive.mode)},
      {"realtime_factor", c.executive.realtime_factor},
      {"communication_step_s", c.communication_step_s},
      {"coupling", executive::to_string(c.coupling)},
      {"input_hold", executive::to_string(c.input_hold)},
      {"end", end_name(res.end)},
      {"end_reason", res.end_reason},
      {"steps_planned", c.steps()},
      {"steps_done", res.steps_done},
      {"final_outputs_t_s", last_step(r) >= 0 ? json(static_cast<double>(last_step(r)) * c.communication_step_s) : json()},
      {"sim_time_s", res.sim_time_s},
      {"wall_time_s", res.wall_time_s},
      {"overrun_policy", executive::to_string(c.executive.overrun_policy)},
      {"pacing", {{"mode", executive::to_string(c.executive.pacing)}, {"spin_margin_us", static_cast<double>(c.executive.spin_margin_ns) / 1e3}}},
      {"cpu_latency",
       {{"requested_us", res.cpu_latency.requested_us},
        {"held", res.cpu_latency.held},
        {"warning", res.cpu_latency.warning}}},
      {"clock",
       {{"source", res.clock.source},
        {"reason", res.clock.reason},
        {"counter_hz", res.clock.counter_hz},
        {"calibration_s", res.clock.calibration_s},
        {"checked_after_s", res.clock.checked_after_s},
        {"drift_s", res.clock.drift_s}}},
      {"warnings", res.warnings},
      {"workers", workers},
      {"partitions", parts},
      {"machine",
       {{"kernel_release", r.machine.kernel_release},
        {"cpu_model", r.machine.cpu_model},
        {"online_cpus", r.machine.online_cpus},
        {"isolated_cpus", r.machine.isolated_cpus},
        {"sched_rt_runtime_us", r.machine.rt_runtime_us},
        {"sched_rt_period_us", r.machine.rt_period_us},
        {"preempt_rt", r.machine.preempt_rt},
        {"host_check", host::to_json(r.host)}}},
  };
  for (const auto& p : r.plugins.all()) {
    nlohmann::json section = p->report();
    if (!section.is_null()) j[p->name()] = std::move(section);
  }
  return j;
}

void print_summary(std::ostream& out, const RunRecord& r) {
  const auto& res = r.result;
  const bool realtime = r.config.executive.mode == executive::Mode::realtime;
  out << end_text(res.end) << (res.end_reason.empty() ? "" : ": " + res.end_reason) << "\n";
  out << std::fixed << std::setprecision(3) << "  " << res.steps_done << " steps, " << res.sim_time_s
      << " s simulated in " << res.wall_time_s << " s wall (";
  out << (res.wall_time_s > 0 ? res.sim_time_s / res.wall_time_s : 0.0) << "x real time)\n";
  print_clock(out, res.clock);
  if (realtime) {
    out << "  pacing " << executive::to_string(r.config.executive.pacing);
    if (r.config.executive.pacing == executive::Pacing::hybrid)
      out << " (polling from " << std::setprecision(1) << static_cast<double>(r.config.executive.spin_margin_ns) / 1e3 << " us before each release)"
          << std::setprecision(3);
    out << "; CPU latency request: ";
    if (res.cpu_latency.held) out << res.cpu_latency.requested_us << " us, held for the run\n";
    else if (res.cpu_latency.requested_us < 0) out << "none (executive.cpu_latency_us: -1)\n";
    else out << "refused\n";
    if (!res.cpu_latency.warning.empty()) out << "  warning: " << res.cpu_latency.warning << "\n";
    for (const auto& warn : res.warnings) out << "  warning: " << warn << "\n";
  }
  // Name columns as wide as their longest entry, a space beyond it: a long name never runs into the next column.
  std::size_t output_width = 24, partition_width = 12;
  for (std::size_t i = 0; i < r.system.num_partitions(); ++i) {
    partition_width = std::max(partition_width, r.system.partition_name(i).size() + 2);
    for (const auto& port : r.system.partition_system(i).outputs())
      output_width = std::max(output_width, r.system.partition_name(i).size() + 1 + port.name.size() + 2);
  }
  if (last_step(r) >= 0) {
    out << "Outputs at t = " << static_cast<double>(last_step(r)) * r.config.communication_step_s << " s:\n";
    for (std::size_t i = 0; i < r.system.num_partitions(); ++i) {
      const auto& sys = r.system.partition_system(i);
      auto y = r.system.outputs(i, last_step(r));
      for (std::size_t j = 0; j < y.size(); ++j)
        out << "  " << std::left << std::setw(static_cast<int>(output_width)) << (r.system.partition_name(i) + "/" + sys.outputs()[j].name)
            << std::right << std::setprecision(6) << std::setw(14) << y[j] << " " << sys.outputs()[j].unit << "\n";
    }
  }
  out << "Solvers:\n  " << std::left << std::setw(static_cast<int>(partition_width)) << "partition" << std::setw(25) << "method" << std::right
      << std::setw(10) << "steps" << std::setw(11) << "RHS evals" << std::setw(10) << "Jacobians" << std::setw(8)
      << "events" << std::setw(30) << "step min/mean/max [us]" << std::setw(22) << "err-test/conv fails"
      << "\n";
  for (std::size_t i = 0; i < r.system.num_partitions(); ++i) {
    const auto& st = r.system.solver_stats(i);
    std::ostringstream steps;
    steps << std::setprecision(3) << st.min_step_s * 1e6 << " / " << st.mean_step_s() * 1e6 << " / "
          << st.max_step_s * 1e6;
    out << "  " << std::left << std::setw(static_cast<int>(partition_width)) << r.system.partition_name(i) << std::setw(25)
        << r.config.partitions[i].solver.method << std::right << std::setw(10) << st.steps << std::setw(11)
        << st.rhs_evaluations << std::setw(10) << st.jacobian_evaluations << std::setw(8) << st.events_located
        << std::setw(30) << steps.str() << std::setw(22)
        << (std::to_string(st.error_test_failures) + " / " + std::to_string(st.convergence_failures)) << "\n";
  }
  // What the partitions' models said (an FMU's logger), the first few.
  for (std::size_t i = 0; i < r.system.num_partitions(); ++i) {
    const std::vector<std::string> messages = partition_messages(r.system.partition_system(i));
    if (messages.empty()) continue;
    out << "Messages of partition '" << r.system.partition_name(i) << "' (" << messages.size()
        << ", all in report.json):\n";
    for (std::size_t m = 0; m < std::min<std::size_t>(messages.size(), 5); ++m) out << "  " << messages[m] << "\n";
  }
  const double period_us = r.config.communication_step_s / r.config.executive.realtime_factor * 1e6;
  for (std::size_t w = 0; w < res.workers.size(); ++w) {
    const auto& wr = res.workers[w];
    out << "Deadline summary, worker " << w << (wr.rt.core < 0 ? " unpinned" : " on CPU " + std::to_string(wr.rt.core))
        << " (" << wr.rt.policy
        << (wr.rt.priority ? " " + std::to_string(wr.rt.priority) : "")
        << (wr.rt.memory_locked ? ", memory locked" : ", memory not locked") << "), period " << std::setprecision(1)
        << period_us << " us:\n";
    out << "  " << std::left << std::setw(14) << "[us]" << std::right << std::setw(9) << "min" << std::setw(9)
        << "mean" << std::setw(9) << "p50" << std::setw(9) << "p99" << std::setw(9) << "p99.9" << std::setw(9)
        << "max" << "\n";
    if (realtime) row(out, "wake latency", wr.wake_latency);
    row(out, "execution", wr.execution);
    if (realtime) row(out, "turnaround", wr.turnaround);
    for (std::size_t i : wr.partitions) {
      row(out, ("  " + r.system.partition_name(i) + " exec").c_str(), res.partition_execution[i]);
      if (realtime) row(out, ("  " + r.system.partition_name(i) + " turn").c_str(), res.partition_turnaround[i]);
    }
    if (realtime) {
      out << "  overruns: " << wr.overruns << " of " << wr.execution.count() << " steps (longest run "
          << wr.longest_overrun_run << ", worst turnaround at step " << wr.worst_turnaround_step << ")";
      if (wr.skipped_releases) out << ", " << wr.skipped_releases << " releases skipped";
      out << "\n";
    } else {
      out << "  as fast as possible: no deadlines\n";
    }
    for (const auto& warn : wr.rt.warnings) out << "  warning: " << warn << "\n";
  }
  if (realtime && !r.host.empty()) {
    const host::Counts n = host::count(r.host);
    out << "Host (as found before the run, without its CPU latency request): " << n.ok << " OK, " << n.warn
        << " WARN, " << n.fail << " FAIL";
    if (n.warn + n.fail) {
      out << ":";
      for (const auto& f : r.host)
        if (f.status != host::Status::ok) out << " " << f.item << " (" << host::to_string(f.status) << ");";
      out << " `hilsim check-host` explains each and what fixes it";
    }
    out << "\n";
  }
  for (const auto& p : r.plugins.all()) p->print_summary(out);
}

void write_step_timing_csv(const std::string& path, const executive::RunResult& result) {
  executive::OutputFile file(path);
  std::ostream& f = file.stream();
  f << "step";
  for (std::size_t w = 0; w < result.workers.size(); ++w)
    f << ",w" << w << " wake_latency [us],w" << w << " execution [us],w" << w << " turnaround [us]";
  f << "\n";
  for (std::int64_t k = 0; k < result.steps_done; ++k) {
    f << k;
    for (const auto& w : result.workers) {
      if (static_cast<std::size_t>(k) < w.steps.size()) {
        const auto& s = w.steps[static_cast<std::size_t>(k)];
        f << "," << s.wake_latency_us << "," << s.execution_us << "," << s.turnaround_us;
      } else {
        f << ",,,";
      }
    }
    f << "\n";
  }
  file.commit();
}

void write_json(const std::string& path, const nlohmann::json& j) {
  executive::OutputFile file(path);
  file.stream() << std::setw(2) << j << "\n";
  file.commit();
}

}  // namespace hilsim::report
