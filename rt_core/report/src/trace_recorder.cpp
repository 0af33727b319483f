#include "hilsim/report/trace_recorder.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace hilsim::report {

TraceRecorder::TraceRecorder(const executive::CoupledSystem& system, std::int64_t steps,
                             long every_n_steps, std::int64_t first_step)
    : every_(every_n_steps), first_(first_step), h_s_(system.communication_step_s()) {
  for (std::size_t i = 0; i < system.num_partitions(); ++i)
    for (const auto& port : system.partition_system(i).outputs())
      columns_.push_back(system.partition_name(i) + "/" + port.name + " [" + port.unit + "]");
  const auto capacity = static_cast<std::size_t>(std::max<std::int64_t>(steps - first_, 0) / every_ + 1);
  time_s_.resize(capacity);
  data_.resize(capacity * columns_.size());
}

void TraceRecorder::on_step_end(std::int64_t k, const executive::CoupledSystem& system) {
  if (k < first_ || (k - first_) % every_ != 0 || rows_ == time_s_.size()) return;
  time_s_[rows_] = static_cast<double>(k) * h_s_;
  double* row = &data_[rows_ * columns_.size()];
  for (std::size_t i = 0; i < system.num_partitions(); ++i)
    for (double y : system.outputs(i, k)) *row++ = y;
  ++rows_;
}

void TraceRecorder::write_csv(const std::string& path) const {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  std::fprintf(f, "t [s]");
  for (const auto& c : columns_) std::fprintf(f, ",%s", c.c_str());
  std::fprintf(f, "\n");
  for (std::size_t r = 0; r < rows_; ++r) {
    std::fprintf(f, "%.9g", time_s_[r]);
    for (std::size_t c = 0; c < columns_.size(); ++c) std::fprintf(f, ",%.17g", value(r, c));
    std::fprintf(f, "\n");
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
}

}  // namespace hilsim::report
