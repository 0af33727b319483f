#include <gtest/gtest.h>

#include <filesystem>

#include "hilsim/config/run_config.hpp"
#include "plugins.hpp"
#include "source_tree.hpp"

namespace hilsim::app {
namespace {

namespace fs = std::filesystem;

// Every shipped configuration reads, with the plugins hilsim has.
TEST(ShippedConfigs, AreValid) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(testing::source_path("configs")))) {
    if (e.path().extension() != ".yaml") continue;
    const auto setups = plugin_setups();
    EXPECT_NO_THROW(config::load_run_config(e.path().string(), {}, pointers(setups))) << e.path();
    ++n;
  }
  EXPECT_GT(n, 0);
}

// The plugins' sections are refused without their plugins: each belongs to one.
TEST(ShippedConfigs, PluginSectionsBelongToThePlugins) {
  const auto setups = plugin_setups();
  for (const auto& s : setups) {
    for (const auto* core : config::core_keys()) EXPECT_NE(core->section, s->keys().section);
  }
}

}  // namespace
}  // namespace hilsim::app
