#include "hilsim/models/assembly.hpp"

#include <gtest/gtest.h>

#include <array>

#include "test_systems.hpp"
#include "two_lags_exact.hpp"

namespace hilsim::models {
namespace {

TEST(Assembly, PartitionedTwoLagsHasOneCrossLinkAndOneExternal) {
  Model m = testing::two_lags_model();
  Assembly a = assemble(m, one_partition_per_component(m));
  ASSERT_EQ(a.partitions.size(), 2u);
  ASSERT_EQ(a.links.size(), 1u);
  EXPECT_EQ(a.partitions[a.links[0].from].name, "lag1");
  EXPECT_EQ(a.partitions[a.links[0].to].name, "lag2");
  ASSERT_EQ(a.externals.size(), 1u);
  EXPECT_EQ(a.externals[0].name, "lag1.u");
}

TEST(Assembly, MonolithicTwoLagsIsOneDiagramWithNoLinks) {
  Model m = testing::two_lags_model();
  Assembly a = assemble(m, single_partition(m, "monolithic"));
  ASSERT_EQ(a.partitions.size(), 1u);
  EXPECT_TRUE(a.links.empty());
  EXPECT_EQ(a.partitions[0].system->num_states(), 2u);
  ASSERT_EQ(a.externals.size(), 1u);
  EXPECT_EQ(a.externals[0].name, "lag1.u");
}

TEST(Assembly, RejectsWiringAndGroupingMistakes) {
  Model m = testing::two_lags_model();
  EXPECT_THROW(assemble(m, {{"p", {"lag1"}}}), AssemblyError);                  // lag2 ungrouped
  EXPECT_THROW(assemble(m, {{"p", {"lag1", "lag2"}}, {"q", {"lag2"}}}), AssemblyError);  // twice
  EXPECT_THROW(assemble(m, {{"p", {"lag1", "lag3"}}}), AssemblyError);          // unknown
  Model bad = testing::two_lags_model();
  bad.connections.push_back({"lag1.z", "lag2.u"});
  EXPECT_THROW(assemble(bad, one_partition_per_component(bad)), AssemblyError);
  Model twice = testing::two_lags_model();
  twice.connections.push_back({"lag2.y", "lag2.u"});
  EXPECT_THROW(assemble(twice, one_partition_per_component(twice)), AssemblyError);
}

TEST(Catalog, TwoLagsReadsItsParameters) {
  ParameterSet p("test.yaml");
  p.set("lag1.tau_s", 0.5, "test.yaml:1", "s");
  p.set("lag1.y0", 0.0, "test.yaml:2", "1");
  p.set("lag2.tau_s", 0.25, "test.yaml:3", "s");
  p.set("lag2.y0", 0.0, "test.yaml:4", "1");
  Model m = make_model("two_lags", p);
  ASSERT_EQ(m.components.size(), 2u);
  EXPECT_EQ(m.components[1]->name(), "lag2");
  EXPECT_THROW(make_model("no_such_model", p), AssemblyError);
}

TEST(Assembly, AnIntegralMustNameAnOutputOfTheSameComponent) {
  // The source declares "rate" as the rate of "X"; a source whose rate
  // names no output is a modelling error caught at assembly.
  class BadRate final : public Subsystem {
   public:
    std::string_view name() const override { return "bad"; }
    std::span<const Port> states() const override { return {}; }
    std::span<const Port> inputs() const override { return {}; }
    std::span<const Port> outputs() const override { return outputs_; }
    bool has_direct_feedthrough() const override { return false; }
    void initial_state(std::span<double>) const override {}
    void derivatives(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}
    void outputs(double, std::span<const double>, std::span<const double>, std::span<double>) const override {}

   private:
    std::array<Port, 1> outputs_{{{"rate", "kg/s", "no_such_output"}}};
  };
  Model m;
  m.components = {std::make_shared<BadRate>(), std::make_shared<testing::Accumulator>()};
  m.connections = {{"bad.rate", "sink.u"}};
  EXPECT_THROW(assemble(m, one_partition_per_component(m)), AssemblyError);
  // Inside one partition the rate is wired directly; no integral is needed.
  EXPECT_NO_THROW(assemble(m, single_partition(m, "mono")));
}

TEST(Assembly, AModelsOwnPartitioningIsItsPartitionedLayout) {
  Model m = testing::two_lags_model(0.5);
  EXPECT_EQ(partitioned(m).size(), 2u);
  m.partitions = {{"both", {"lag1", "lag2"}}};
  Assembly a = assemble(m, partitioned(m));
  ASSERT_EQ(a.partitions.size(), 1u);
  EXPECT_EQ(a.partitions[0].name, "both");
}

}  // namespace
}  // namespace hilsim::models
