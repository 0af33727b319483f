#include "hilsim/can_bridge/bindings.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "hilsim/config/run_config.hpp"
#include "engine_can_config.hpp"
#include "source_tree.hpp"

namespace hilsim::can_bridge {
namespace {

namespace fs = std::filesystem;

TEST(UnitConversion, ConvertsWithinAQuantityAndRefusesAcross) {
  EXPECT_DOUBLE_EQ(unit_conversion("Pa", "kPa")(101325.0), 101.325);
  EXPECT_DOUBLE_EQ(unit_conversion("kPa", "Pa")(101.325), 101325.0);
  EXPECT_NEAR(unit_conversion("K", "degC")(300.0), 26.85, 1e-12);
  EXPECT_NEAR(unit_conversion("degC", "K")(26.85), 300.0, 1e-12);
  EXPECT_NEAR(unit_conversion("mg", "kg")(15.4), 1.54e-5, 1e-18);
  EXPECT_DOUBLE_EQ(unit_conversion("1", "%")(0.13), 13.0);
  EXPECT_DOUBLE_EQ(unit_conversion("kg/s", "g/s")(0.05), 50.0);
  EXPECT_DOUBLE_EQ(unit_conversion("rpm", "rpm")(2500.0), 2500.0);
  EXPECT_THROW(unit_conversion("K", "kPa"), std::invalid_argument);
  EXPECT_THROW(unit_conversion("rpm", "rad/s"), std::invalid_argument);  // not in the table: refused, not guessed
}

class BindingsTest : public ::testing::Test {
 protected:
  BindingsTest()
      : cfg_(testing::engine_can_core_config()),
        system_(cfg_.assembly, cfg_.partitions, cfg_.coupling, cfg_.communication_step_s, cfg_.inputs) {}
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("hilsim_bind_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    shipped_ = [] {
      std::ifstream in(testing::source_path("configs/can/engine_bindings.yaml"));
      return std::string(std::istreambuf_iterator<char>(in), {});
    }();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The shipped bindings with `from` replaced by `to`, written next to a
  // copy-free reference to the real DBC.
  std::string variant(const std::string& from, const std::string& to) {
    std::string text = std::regex_replace(shipped_, std::regex("dbc: \\.\\./engine\\.dbc"),
                                          "dbc: " + testing::source_path("configs/engine.dbc"));
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    const std::string path = (dir_ / "bindings.yaml").string();
    std::ofstream(path) << text;
    return path;
  }
  std::string error_of(const std::string& path, const executive::CoupledSystem* system = nullptr) {
    try {
      load_bindings(path, compiled_dbc(), system ? *system : system_);
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  std::size_t external(const std::string& name) const {
    for (std::size_t e = 0; e < system_.externals().size(); ++e)
      if (system_.externals()[e].name == name) return e;
    return SIZE_MAX;
  }

  config::RunConfig cfg_;
  executive::CoupledSystem system_;
  fs::path dir_;
  std::string shipped_;
};

TEST_F(BindingsTest, TheShippedBindingsCoverEveryFrameWithItsUnitConversions) {
  const Bindings b = load_bindings(testing::source_path("configs/can/engine_bindings.yaml"), compiled_dbc(), system_);
  EXPECT_EQ(b.transmit.size(), 8u);
  ASSERT_EQ(b.receive.size(), 4u);
  for (const TxFrame& f : b.transmit) {
    EXPECT_EQ(f.signals.size(), f.message->signals.size());
    EXPECT_EQ(f.period_steps, std::llround(f.message->cycle_ms * 1e-3 / 50e-6)) << f.message->name;
  }
  const TxFrame& intake = b.transmit[2];
  ASSERT_EQ(intake.message->name, "ENG_Intake");
  EXPECT_DOUBLE_EQ(intake.signals[0].to_dbc(50000.0), 50.0);  // MAP: Pa -> kPa
  EXPECT_DOUBLE_EQ(intake.signals[2].to_dbc(0.05), 50.0);     // MAF: kg/s -> g/s
  const RxFrame& airpath = b.receive[0];
  EXPECT_DOUBLE_EQ(airpath.timeout_s, 0.05);
  EXPECT_EQ(airpath.signals[1].external, external("airpath.wastegate_cmd"));
  EXPECT_DOUBLE_EQ(airpath.signals[1].to_model(airpath.signals[1].failsafe_dbc), 1.0);  // 100 % -> open
  const RxFrame& fuel = b.receive[2];
  EXPECT_EQ(fuel.signals[3].external, external("cyl4.fuel_mass"));
  EXPECT_NEAR(fuel.signals[3].to_model(15.4), 1.54e-5, 1e-18);  // mg -> kg
  EXPECT_FALSE(fuel.signals[3].hold);
  const RxFrame& dyno = b.receive[3];
  ASSERT_EQ(dyno.message->name, "BENCH_Dyno");
  EXPECT_TRUE(dyno.signals[0].hold);  // the dynamometer keeps its speed
  EXPECT_EQ(dyno.signals[0].external, external("crankshaft.speed_setpoint"));
}

TEST_F(BindingsTest, ErrorsNameTheFileLineKeyAndWhatWasExpected) {
  std::string e = error_of(variant("  ENG_Speed:", "  ENG_Sped:"));
  EXPECT_NE(e.find("bindings.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("'transmit.ENG_Sped': no frame 'ENG_Sped' in engine.dbc (did you mean 'ENG_Speed'?)"), std::string::npos) << e;

  e = error_of(variant("  ECU_Fuel:", "  ENG_Status:"));
  EXPECT_NE(e.find("'receive.ENG_Status': frame 'ENG_Status' is sent by the simulator"), std::string::npos) << e;

  e = error_of(variant("MAP: sensors.map", "MAP: sensors.mapp"));
  EXPECT_NE(e.find("'transmit.ENG_Intake.MAP': no model output 'sensors.mapp' (did you mean 'sensors.map'?)"), std::string::npos) << e;

  e = error_of(variant("MAP: sensors.map", "MAP: sensors.T_im"));
  EXPECT_NE(e.find("'transmit.ENG_Intake.MAP': cannot convert 'K' to 'kPa'"), std::string::npos) << e;

  e = error_of(variant("    MAF: sensors.maf\n", ""));
  EXPECT_NE(e.find("'transmit.ENG_Intake': signal 'MAF' has no source"), std::string::npos) << e;

  e = error_of(variant("FuelMassCyl4: {input: cyl4.fuel_mass, failsafe: 0.0}", "FuelMassCyl4: {input: cyl4.fuel_mass, failsafe: 200}"));
  EXPECT_NE(e.find("'receive.ECU_Fuel.signals.FuelMassCyl4.failsafe'"), std::string::npos) << e;
  EXPECT_NE(e.find("a number in [0, 100]"), std::string::npos) << e;

  e = error_of(variant("{input: cyl4.fuel_mass,", "{input: cyl4.fuel_mas,"));
  EXPECT_NE(e.find("no external input 'cyl4.fuel_mas' (did you mean 'cyl4.fuel_mass'?)"), std::string::npos) << e;

  e = error_of(variant("{input: cyl4.fuel_mass,", "{input: cyl3.fuel_mass,"));
  EXPECT_NE(e.find("'cyl3.fuel_mass' is already driven by another signal of this frame"), std::string::npos) << e;

  e = error_of(variant("      FuelMassCyl4:", "      FuelMassCyl5:"));
  EXPECT_NE(e.find("signal 'FuelMassCyl4' is not bound"), std::string::npos) << e;

  e = error_of(variant("    timeout_ms: 50\n    signals:\n      SparkAdvCyl1", "    timeout_ms: -1\n    signals:\n      SparkAdvCyl1"));
  EXPECT_NE(e.find("'receive.ECU_Ignition.timeout_ms'"), std::string::npos) << e;
}

TEST_F(BindingsTest, ADbcEditedSinceTheBuildIsRefused) {
  const fs::path copy = dir_ / "engine.dbc";
  fs::copy_file(testing::source_path("configs/engine.dbc"), copy);
  std::ofstream(copy, std::ios::app) << "\n";
  std::string path = variant("dbc: " + testing::source_path("configs/engine.dbc"), "dbc: engine.dbc");
  const std::string e = error_of(path);
  EXPECT_NE(e.find("is not the DBC this binary was built from (engine.dbc, since changed); rebuild"), std::string::npos) << e;
  fs::remove(copy);
  EXPECT_NE(error_of(path).find("cannot read"), std::string::npos);
}

TEST_F(BindingsTest, ACycleThatIsNoWholeNumberOfStepsIsRefused) {
  executive::CoupledSystem coarse(cfg_.assembly, cfg_.partitions, cfg_.coupling, 300e-6, cfg_.inputs);
  const std::string e = error_of(testing::source_path("configs/can/engine_bindings.yaml"), &coarse);
  EXPECT_NE(e.find("'transmit.ENG_Speed': its cycle time, 10 ms, is not a whole number of communication steps"), std::string::npos) << e;
}

}  // namespace
}  // namespace hilsim::can_bridge
