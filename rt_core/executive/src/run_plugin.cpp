#include "hilsim/executive/run_plugin.hpp"

#include <stdexcept>

namespace hilsim::executive {

void RunPlugins::add(std::unique_ptr<RunPlugin> plugin) {
  if (!plugin) return;
  // A sink knows the producers built before it, and no others.
  if (plugin->event_catalog())
    for (const auto& p : plugins_)
      if (p->event_sink())
        throw std::logic_error(std::string("run plugin '") + plugin->name() + "' produces events but comes after the sink '" +
                               p->name() + "': list producers first");
  plugins_.push_back(std::move(plugin));
}

std::vector<EventCatalog> RunPlugins::catalogs() const {
  std::vector<EventCatalog> out;
  for (const auto& p : plugins_)
    if (const EventCatalog* c = p->event_catalog()) out.push_back(*c);
  return out;
}

std::vector<Observer*> RunPlugins::observers() const {
  std::vector<Observer*> out;
  for (const auto& p : plugins_)
    if (Observer* o = p->observer()) out.push_back(o);
  return out;
}

std::vector<StepProbe*> RunPlugins::probes() const {
  std::vector<StepProbe*> out;
  for (const auto& p : plugins_)
    if (StepProbe* o = p->probe()) out.push_back(o);
  return out;
}

StepGate* RunPlugins::gate() const {
  StepGate* found = nullptr;
  for (const auto& p : plugins_)
    if (StepGate* g = p->gate()) {
      if (found) throw std::logic_error("two run plugins gate the steps; a lock-step run has one gate");
      found = g;
    }
  return found;
}

void RunPlugins::start(const Executive& exec, const RunDescription& run) {
  EventSink* sink = nullptr;
  for (const auto& p : plugins_)
    if (EventSink* s = p->event_sink()) {
      if (!sink) sink = s;
      p->start({exec, run});
    }
  std::size_t producer = 0;
  for (const auto& p : plugins_) {
    if (p->event_sink()) continue;
    p->start({exec, run, p->event_catalog() ? sink : nullptr, producer});
    if (p->event_catalog()) ++producer;
  }
}

void RunPlugins::stop(const RunResult& result) {
  for (const auto& p : plugins_)
    if (!p->event_sink()) p->stop(result);
  for (const auto& p : plugins_)
    if (p->event_sink()) p->stop(result);
}

nlohmann::json to_json(const DurationStats& s) {
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : s.nonempty_bins()) bins.push_back({b.lo_ns, b.hi_ns, b.count});
  return {{"count", s.count()},
          {"min_ns", s.min_ns()},
          {"mean_ns", s.mean_ns()},
          {"p50_ns", s.percentile_ns(0.50)},
          {"p99_ns", s.percentile_ns(0.99)},
          {"p999_ns", s.percentile_ns(0.999)},
          {"max_ns", s.max_ns()},
          {"histogram_bins_lo_hi_count", bins}};
}

nlohmann::json to_json(const RtObtained& t) {
  return {{"core", t.core}, {"policy", t.policy}, {"priority", t.priority}, {"warnings", t.warnings}};
}

}  // namespace hilsim::executive
