#include "hilsim/report/trace_recorder.hpp"

#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/output_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace hilsim::report {

TraceRecorder::TraceRecorder(const executive::CoupledSystem& system, std::int64_t steps,
                             long every_n_steps, std::int64_t first_step, ColumnNames names)
    : system_(system), every_(every_n_steps), first_(first_step), h_s_(system.communication_step_s()) {
  for (std::size_t i = 0; i < system.num_partitions(); ++i)
    for (const auto& port : system.partition_system(i).outputs())
      columns_.push_back((names == ColumnNames::port_unit ? "" : system.partition_name(i) + "/") + port.name + " [" +
                         port.unit + "]");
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
  executive::OutputFile file(path);
  std::ostream& f = file.stream();
  f << "t [s]";
  for (const auto& c : columns_) f << "," << c;
  f << "\n";
  // The text of printf's %.9g (time) and %.17g (values: round trip), by
  // std::to_chars: glibc's printf takes a multi-precision path per number,
  // which made writing a 2 s trace at every other 50 us step most of a run.
  std::vector<char> line(32 * (columns_.size() + 1) + 2);
  for (std::size_t r = 0; r < rows_; ++r) {
    char* p = line.data();
    char* const end = line.data() + line.size();
    p = std::to_chars(p, end, time_s_[r], std::chars_format::general, 9).ptr;
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      *p++ = ',';
      p = std::to_chars(p, end, value(r, c), std::chars_format::general, 17).ptr;
    }
    *p++ = '\n';
    f.write(line.data(), p - line.data());
  }
  file.commit();
}

void TraceRecorder::stop(const executive::RunResult& result) {
  // A run that failed may have recorded the step that failed it (another
  // worker's partition can fail after worker 0 saw it published, with the
  // values that failed it): the file ends at the last step every partition
  // completed.
  const double last_s = static_cast<double>(result.outputs_step) * h_s_;
  while (rows_ > 0 && time_s_[rows_ - 1] > last_s) --rows_;
  if (result.outputs_step == result.steps_done) on_step_end(result.outputs_step, system_);
}

std::vector<std::string> TraceRecorder::write_files(const std::string& dir) const {
  const std::string path = dir + "/outputs.csv";
  write_csv(path);
  return {path};
}

namespace {

const config::KeyTable kTrace{"trace", {
    config::integer("every_n_steps", 1, 1, 1'000'000'000,
                    "outputs.csv keeps every N-th step, and ends with the outputs at the run's end time "
                    "(t = duration) when that falls on its grid"),
    config::number("start_s", 0.0, 0.0, 1e6,
                   "outputs.csv starts at this simulated time (a long run, a short window)"),
    config::choice("column_names", "partition_port_unit", {"partition_port_unit", "port_unit"},
                   "how outputs.csv names a column: `partition/port [unit]`, as the LCM log and the CAN bindings "
                   "name a signal, or `port [unit]` (`<component>.<variable> [unit]` in a system model, as an FMU "
                   "names its variables: hilsim simulate's), refused where two partitions have an output of one name"),
}};

class TraceSetup final : public config::PluginSetup {
 public:
  const config::KeyTable& keys() const override { return kTrace; }
  void read(config::Section& s, const config::RunConfig&) override {
    every_ = s.integer("every_n_steps");
    start_s_ = s.number("start_s");
    names_ = s.choice("column_names") == "port_unit" ? ColumnNames::port_unit : ColumnNames::partition_port_unit;
    names_where_ = s.where("column_names");
  }
  std::unique_ptr<executive::RunPlugin> build(const config::BuildContext& c) const override {
    auto trace = std::make_unique<TraceRecorder>(c.system, c.run.steps(), every_,
                                                 std::llround(start_s_ / c.run.communication_step_s), names_);
    std::vector<std::string> seen;
    for (const std::string& column : trace->column_names()) {
      if (std::find(seen.begin(), seen.end(), column) != seen.end())
        throw config::ConfigError(names_where_ + ": 'trace.column_names': port_unit: two partitions have an output '" +
                                  column + "'; partition_port_unit tells them apart");
      seen.push_back(column);
    }
    return trace;
  }

 private:
  long every_ = 1;
  double start_s_ = 0.0;
  ColumnNames names_ = ColumnNames::partition_port_unit;
  std::string names_where_;
};

}  // namespace

std::unique_ptr<config::PluginSetup> trace_setup() { return std::make_unique<TraceSetup>(); }

}  // namespace hilsim::report
