#include "hilsim/report/run_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace hilsim::report {

namespace fs = std::filesystem;

const std::vector<std::string>& RunFolder::run_files() {
  static const std::vector<std::string> files{"report.json", "outputs.csv", "step_timing.csv", "run.lcmlog"};
  return files;
}

void create_output_folder(const std::string& dir, const std::string& choose) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!ec && !fs::is_directory(dir, ec)) ec = std::make_error_code(std::errc::not_a_directory);
  if (ec || access(dir.c_str(), W_OK) != 0)
    throw RunFolderError("cannot write the output folder '" + dir + "'" +
                         (ec ? ": " + ec.message() : ": " + std::string(std::strerror(errno))) + " (" + choose + ")");
}

RunFolder::RunFolder(const std::string& dir) : dir_(dir) {
  create_output_folder(dir, "set run.output_dir or --out");
  const std::string lock = (fs::path(dir) / ".hilsim.lock").string();
  lock_fd_ = open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    throw RunFolderError("cannot create the lock '" + lock + "': " + std::strerror(errno));
  // The lock goes with the descriptor: a crashed run leaves none behind.
  if (flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    std::string holder;
    std::ifstream(lock) >> holder;
    close(lock_fd_);
    lock_fd_ = -1;
    throw RunFolderError("the output folder '" + dir + "' is in use by another run" +
                         (holder.empty() ? std::string() : " (pid " + holder + ")") +
                         ": give this run its own --out, or wait for that one to end");
  }
  const std::string pid = std::to_string(getpid()) + "\n";
  if (ftruncate(lock_fd_, 0) != 0 || write(lock_fd_, pid.data(), pid.size()) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    close(lock_fd_);
    lock_fd_ = -1;
    throw RunFolderError("cannot write the lock '" + lock + "': " + std::strerror(err));
  }
}

std::vector<std::string> RunFolder::clear() const {
  std::vector<std::string> cleared;
  std::error_code ec;
  for (const auto& name : run_files()) {
    // NAME.part: what a run killed while writing NAME left (executive::OutputFile).
    for (const std::string& file : {name, name + ".part"}) {
      const fs::path p = fs::path(dir_) / file;
      if (!fs::exists(p, ec)) continue;
      if (!fs::remove(p, ec) || ec)
        throw RunFolderError("cannot clear the earlier run's '" + p.string() + "': " + ec.message());
      cleared.push_back(file);
    }
  }
  return cleared;
}

RunFolder::~RunFolder() {
  if (lock_fd_ >= 0) close(lock_fd_);
}

}  // namespace hilsim::report
