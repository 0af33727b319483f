// RunPlugins: what each plugin offers reaches the run, sinks start before
// and stop after the producers, and each producer's events go to the sink
// under its own index.
#include "hilsim/executive/run_plugin.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "two_lags_exact.hpp"

namespace hilsim::executive {
namespace {

std::vector<std::string> g_calls;

class Producer final : public RunPlugin, public Observer {
 public:
  explicit Producer(std::string name) : name_(std::move(name)) { catalog_.producer = name_; }
  const char* name() const override { return name_.c_str(); }
  Observer* observer() override { return this; }
  const EventCatalog* event_catalog() const override { return &catalog_; }
  void on_step_end(std::int64_t, const CoupledSystem&) override {}
  void start(const PluginStart& s) override {
    g_calls.push_back("start " + name_);
    sink = s.events, producer = s.producer;
  }
  void stop(const RunResult&) override { g_calls.push_back("stop " + name_); }
  EventSink* sink = nullptr;
  std::size_t producer = 99;

 private:
  std::string name_;
  EventCatalog catalog_;
};

class Sink final : public RunPlugin, public EventSink, public StepProbe {
 public:
  const char* name() const override { return "sink"; }
  EventSink* event_sink() override { return this; }
  StepProbe* probe() override { return this; }
  void on_event(std::size_t, const RunEvent&) override {}
  void on_partitions_stepped(std::size_t, std::int64_t, const CoupledSystem&) override {}
  void on_step_timed(std::size_t, std::int64_t, const StepRecord&) override {}
  void start(const PluginStart&) override { g_calls.push_back("start sink"); }
  void stop(const RunResult&) override { g_calls.push_back("stop sink"); }
};

TEST(RunPlugins, SinksStartFirstAndStopLastAndProducersAreNumbered) {
  g_calls.clear();
  RunPlugins plugins;
  auto* a = new Producer("a");
  plugins.add(std::unique_ptr<RunPlugin>(a));
  plugins.add(nullptr);  // a plugin its settings leave off
  auto* b = new Producer("b");
  plugins.add(std::unique_ptr<RunPlugin>(b));
  ASSERT_EQ(plugins.catalogs().size(), 2u);  // what a sink built now would record
  EXPECT_EQ(plugins.catalogs()[1].producer, "b");
  auto* sink = new Sink;
  plugins.add(std::unique_ptr<RunPlugin>(sink));
  EXPECT_EQ(plugins.all().size(), 3u);
  EXPECT_EQ(plugins.observers(), (std::vector<Observer*>{a, b}));
  EXPECT_EQ(plugins.probes(), (std::vector<StepProbe*>{sink}));

  models::Model m = testing::two_lags_model(0.5);
  CoupledSystem system(models::assemble(m, models::one_partition_per_component(m)),
                       {{"lag1", {"rk4", 5e-4}}, {"lag2", {"rk4", 5e-4}}}, Coupling::relaxed, 1e-3, {{"lag1.u", 1.0}});
  Executive exec(system, ExecutiveSettings{});
  plugins.start(exec, RunDescription{});
  plugins.stop(RunResult{});
  EXPECT_EQ(g_calls, (std::vector<std::string>{"start sink", "start a", "start b", "stop a", "stop b", "stop sink"}));
  EXPECT_EQ(a->sink, sink);
  EXPECT_EQ(a->producer, 0u);
  EXPECT_EQ(b->producer, 1u);
  // A producer after the sink would send events the sink has no catalog for.
  EXPECT_THROW(plugins.add(std::make_unique<Producer>("late")), std::logic_error);
}

}  // namespace
}  // namespace hilsim::executive
