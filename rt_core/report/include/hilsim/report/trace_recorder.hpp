// The CSV trace, a run plugin: an observer that keeps every partition
// output every N steps from a first step on, in a buffer sized before the
// run, adds the outputs at the end time (which no step produced) when the
// run ends cleanly, and writes outputs.csv afterwards.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hilsim/config/plugin_setup.hpp"
#include "hilsim/executive/executive.hpp"
#include "hilsim/executive/run_plugin.hpp"

namespace hilsim::report {

// How outputs.csv names a column: "partition/port [unit]", as the LCM log
// and the CAN bindings name a signal, or "port [unit]" ("BB.h [m]": a system
// model's component and variable, as an FMU names it).
enum class ColumnNames { partition_port_unit, port_unit };

class TraceRecorder final : public executive::Observer, public executive::RunPlugin {
 public:
  TraceRecorder(const executive::CoupledSystem& system, std::int64_t steps, long every_n_steps,
                std::int64_t first_step = 0, ColumnNames names = ColumnNames::partition_port_unit);

  void on_step_end(std::int64_t k, const executive::CoupledSystem& system) override;

  const char* name() const override { return "trace"; }
  executive::Observer* observer() override { return this; }
  void stop(const executive::RunResult& result) override;
  std::vector<std::string> write_files(const std::string& dir) const override;  // outputs.csv

  std::size_t rows() const { return rows_; }
  std::size_t columns() const { return columns_.size(); }
  double time_s(std::size_t row) const { return time_s_[row]; }
  double value(std::size_t row, std::size_t column) const { return data_[row * columns_.size() + column]; }
  const std::vector<std::string>& column_names() const { return columns_; }

  // Throws executive::EnvironmentError naming the path when it cannot be written.
  void write_csv(const std::string& path) const;

 private:
  const executive::CoupledSystem& system_;
  long every_;
  std::int64_t first_;
  double h_s_;
  std::vector<std::string> columns_;
  std::vector<double> time_s_, data_;
  std::size_t rows_ = 0;
};

// trace: every_n_steps, start_s, column_names.
std::unique_ptr<config::PluginSetup> trace_setup();

}  // namespace hilsim::report
