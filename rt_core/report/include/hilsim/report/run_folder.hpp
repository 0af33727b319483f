// A run owns its output folder: an advisory lock keeps a second run out
// while the first runs, and what an earlier run left there (its report,
// traces and LCM log) is cleared before this one writes, so the folder
// never holds files of two runs side by side. Other files are left alone.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hilsim::report {

// The folder cannot be owned: another run holds it, or it cannot be written.
class RunFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunFolder {
 public:
  // The files a run writes into its folder; the earlier run's are cleared.
  static const std::vector<std::string>& run_files();

  // Creates the folder if needed, takes its lock (.hilsim.lock, with this
  // process's pid in it) and clears run_files(). Throws RunFolderError
  // naming the folder and, when another run holds it, that run's pid.
  explicit RunFolder(const std::string& dir);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  // The earlier run's files that were cleared, by name.
  const std::vector<std::string>& cleared() const { return cleared_; }

 private:
  int lock_fd_ = -1;
  std::vector<std::string> cleared_;
};

}  // namespace hilsim::report
