#include "hilsim/executive/output_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hilsim/executive/environment_error.hpp"

namespace hilsim::executive {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("hilsim_output_file_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::stringstream s;
  s << std::ifstream(p).rdbuf();
  return s.str();
}

TEST(OutputFile, ReplacesTheEarlierFileOnlyWhenCommitted) {
  const fs::path dir = fresh_dir("commit");
  const fs::path path = dir / "report.json";
  std::ofstream(path) << "earlier run\n";
  {
    OutputFile f(path.string());
    f.stream() << "this run\n";
    // Until it is committed a reader sees the earlier file, never half of this one.
    EXPECT_EQ(read(path), "earlier run\n");
    f.commit();
  }
  EXPECT_EQ(read(path), "this run\n");
  EXPECT_FALSE(fs::exists(dir / "report.json.part"));
  fs::remove_all(dir);
}

TEST(OutputFile, AbandonedOnAnExceptionLeavesNoPartialFile) {
  const fs::path dir = fresh_dir("abandon");
  const fs::path path = dir / "outputs.csv";
  try {
    OutputFile f(path.string());
    f.stream() << "t [s]\n0";
    throw std::runtime_error("a run that fails half-way through its files");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir / "outputs.csv.part"));
  fs::remove_all(dir);
}

TEST(OutputFile, AnUnwritableFolderIsNamed) {
  const fs::path dir = fresh_dir("missing") / "no_such_folder";
  try {
    OutputFile f((dir / "report.json").string());
    FAIL() << "opened a file in a missing folder";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '" + (dir / "report.json").string() + "'"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace hilsim::executive
