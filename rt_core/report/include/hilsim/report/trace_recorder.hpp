// An observer that keeps every partition output every N steps from a first
// step on, in a buffer sized before the run, and writes it as CSV afterwards.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hilsim/executive/executive.hpp"

namespace hilsim::report {

class TraceRecorder final : public executive::Observer {
 public:
  TraceRecorder(const executive::CoupledSystem& system, std::int64_t steps, long every_n_steps,
                std::int64_t first_step = 0);

  void on_step_end(std::int64_t k, const executive::CoupledSystem& system) override;

  std::size_t rows() const { return rows_; }
  std::size_t columns() const { return columns_.size(); }
  double time_s(std::size_t row) const { return time_s_[row]; }
  double value(std::size_t row, std::size_t column) const { return data_[row * columns_.size() + column]; }
  const std::vector<std::string>& column_names() const { return columns_; }  // "partition/port [unit]"

  // Throws std::runtime_error naming the path when it cannot be written.
  void write_csv(const std::string& path) const;

 private:
  long every_;
  std::int64_t first_;
  double h_s_;
  std::vector<std::string> columns_;
  std::vector<double> time_s_, data_;
  std::size_t rows_ = 0;
};

}  // namespace hilsim::report
