// A file of the run folder, there whole or not at all: written as NAME.part
// and renamed over NAME once complete. A reader (the ECU side, a campaign)
// never sees half a report from a run killed while writing it.
#pragma once

#include <fstream>
#include <string>

namespace hilsim::executive {

class OutputFile {
 public:
  // Throws EnvironmentError naming the file when its folder is not writable.
  explicit OutputFile(std::string path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  // Not committed (an exception on the way): the partial file goes.
  ~OutputFile();

  std::ostream& stream() { return out_; }
  // Flushes, checks every write and renames into place; throws EnvironmentError.
  void commit();

 private:
  std::string path_, part_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace hilsim::executive
