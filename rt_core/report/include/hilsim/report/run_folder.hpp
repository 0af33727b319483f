// A run owns its output folder: an advisory lock keeps a second run out
// while the first runs, and what an earlier run left there (its report,
// traces and LCM log) is cleared when this one starts, so the folder never
// holds files of two runs side by side. Other files are left alone.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "hilsim/executive/environment_error.hpp"

namespace hilsim::report {

// The folder cannot be owned: another run holds it, or it cannot be written.
class RunFolderError : public executive::EnvironmentError {
 public:
  using executive::EnvironmentError::EnvironmentError;
};

// Creates `dir` if needed and checks that it can be written. Throws
// RunFolderError naming the folder, why not, and `choose` (how the user
// picks another, e.g. "set run.output_dir or --out").
void create_output_folder(const std::string& dir, const std::string& choose);

class RunFolder {
 public:
  // The files a run writes into its folder; the earlier run's are cleared.
  static const std::vector<std::string>& run_files();

  // Creates the folder if needed and takes its lock (.hilsim.lock, with
  // this process's pid in it). Throws RunFolderError naming the folder and,
  // when another run holds it, that run's pid.
  explicit RunFolder(const std::string& dir);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  // Removes the earlier run's run_files(), once this run is sure to start
  // (a run refused at set-up keeps them), and returns their names.
  std::vector<std::string> clear() const;

 private:
  std::string dir_;
  int lock_fd_ = -1;
};

}  // namespace hilsim::report
