#include "hilsim/models/assembly.hpp"

#include <gtest/gtest.h>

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
  p.set("lag1.tau_s", 0.5, "test.yaml:1");
  p.set("lag1.y0", 0.0, "test.yaml:2");
  p.set("lag2.tau_s", 0.25, "test.yaml:3");
  p.set("lag2.y0", 0.0, "test.yaml:4");
  Model m = make_model("two_lags", p);
  ASSERT_EQ(m.components.size(), 2u);
  EXPECT_EQ(m.components[1]->name(), "lag2");
  EXPECT_THROW(make_model("no_such_model", p), AssemblyError);
}

}  // namespace
}  // namespace hilsim::models
