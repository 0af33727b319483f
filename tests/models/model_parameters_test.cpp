// Each model's parameter declarations against what it reads and what the
// shipped parameter files give.
#include <gtest/gtest.h>

#include "hilsim/config/run_config.hpp"
#include "hilsim/models/assembly.hpp"
#include "hilsim/models/parameters.hpp"
#include "source_tree.hpp"

namespace hilsim::models {
namespace {

// What a model's declarations list is what it reads: the shipped files give
// exactly the declared keys (those with a default may be left out), in the
// declared units.
TEST(ParameterDeclarations, EachModelDeclaresWhatItsShippedParametersGive) {
  for (const auto& [model, file] : {std::pair{"engine", "configs/params/engine.yaml"},
                                    std::pair{"two_lags", "configs/params/two_lags.yaml"}}) {
    const ParameterSet p = config::load_parameters(testing::source_path(file));
    const ParameterDeclarations declared = model_parameters(model);
    for (const auto& d : declared.all()) {
      auto it = p.entries().find(d.key);
      if (it == p.entries().end()) {
        EXPECT_TRUE(d.spec.default_value) << model << ": " << d.key << " declared, not in " << file;
        continue;
      }
      EXPECT_EQ(it->second.unit, d.spec.unit) << d.key;
    }
    for (const auto& [key, e] : p.entries()) EXPECT_NE(declared.find(key), nullptr) << file << ": " << key;
  }
}

TEST(ParameterDeclarations, AParameterTwoComponentsReadIsListedOnceWithBoth) {
  const ParameterDeclarations declared = model_parameters("engine");
  const auto* afr = declared.find("fuel.afr_stoich");
  ASSERT_NE(afr, nullptr);
  EXPECT_EQ(afr->used_by, (std::vector<std::string>{"airpath", "sensors", "cylinders"}));
  EXPECT_NE(declared.find("firing.cyl3_deg"), nullptr);
  EXPECT_NE(declared.find("valves.exhaust.close_deg"), nullptr);
  constexpr ParameterSpec kTau{"tau_s", "s", 1e-6, 10.0, "test"}, kOtherRange{"tau_s", "s", 0.0, 1.0, "test"};
  ParameterDeclarations clash;
  clash.add("a", std::span{&kTau, 1});
  EXPECT_THROW(clash.add("b", std::span{&kOtherRange, 1}), std::logic_error);
}

}  // namespace
}  // namespace hilsim::models
