#include "hilsim/executive/output_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

#include "hilsim/executive/environment_error.hpp"

namespace hilsim::executive {

namespace {

// iostreams do not promise errno: 0 after a failure says nothing, so say that much.
EnvironmentError cannot_write(const std::string& path, int err) {
  return EnvironmentError("cannot write '" + path + "': " + (err ? std::strerror(err) : "the write failed"));
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)), part_(path_ + ".part"), out_(part_) {
  if (!out_) throw cannot_write(path_, errno);
}

OutputFile::~OutputFile() {
  if (!committed_) std::remove(part_.c_str());
}

void OutputFile::commit() {
  out_.close();
  if (!out_) throw cannot_write(path_, errno);
  if (std::rename(part_.c_str(), path_.c_str()) != 0) throw cannot_write(path_, errno);
  committed_ = true;
}

}  // namespace hilsim::executive
