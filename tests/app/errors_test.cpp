// One error taxonomy: every error a part throws for the user to act on is a
// hilsim::Error of one kind, from which `hilsim` takes the exit code in one
// table (apps/hilsim/main.cpp; the CLI tests check the codes themselves).
#include "hilsim/models/error.hpp"

#include <gtest/gtest.h>

#include <type_traits>

#include "hilsim/can_bridge/socketcan.hpp"
#include "hilsim/config/yaml_schema.hpp"
#include "hilsim/executive/environment_error.hpp"
#include "hilsim/executive/state_file.hpp"
#include "hilsim/fmu/model_description.hpp"
#include "hilsim/fmu_export/package.hpp"
#include "hilsim/logger/lcm_logger.hpp"
#include "hilsim/models/assembly.hpp"
#include "hilsim/models/parameters.hpp"
#include "hilsim/report/run_folder.hpp"

namespace hilsim {
namespace {

template <class E>
ErrorKind kind_of() {
  static_assert(std::is_base_of_v<Error, E>, "every named error is a hilsim::Error");
  try {
    throw E("x");
  } catch (const Error& e) {
    return e.kind();
  }
}

TEST(Errors, EachNamedErrorIsOfTheKindItsExitCodeComesFrom) {
  EXPECT_EQ(kind_of<config::ConfigError>(), ErrorKind::configuration);
  EXPECT_EQ(kind_of<models::ParameterError>(), ErrorKind::input);
  EXPECT_EQ(kind_of<models::AssemblyError>(), ErrorKind::input);
  EXPECT_EQ(kind_of<fmu::FmuError>(), ErrorKind::input);
  EXPECT_EQ(kind_of<executive::StateFileError>(), ErrorKind::input);
  EXPECT_EQ(kind_of<executive::EnvironmentError>(), ErrorKind::environment);
  EXPECT_EQ(kind_of<report::RunFolderError>(), ErrorKind::environment);
  EXPECT_EQ(kind_of<logger::LoggerError>(), ErrorKind::environment);
  EXPECT_EQ(kind_of<can_bridge::CanError>(), ErrorKind::environment);
  EXPECT_EQ(kind_of<fmu_export::ExportError>(), ErrorKind::environment);
}

TEST(Errors, OneDidYouMeanWithinTwoEdits) {
  EXPECT_EQ(did_you_mean("couplnig", {"coupling", "order"}), " (did you mean 'coupling'?)");
  EXPECT_EQ(did_you_mean("xyz", {"coupling"}), "");
  EXPECT_EQ(closest("cyl9", {"cyl1", "cyl2"}), "cyl1");  // the first of the closest
  EXPECT_EQ(closest("airpath", {}), std::nullopt);
}

}  // namespace
}  // namespace hilsim
