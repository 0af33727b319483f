// Which model port each DBC signal carries (configs/can/*.yaml): engine
// outputs into the transmitted frames, received commands into external
// inputs with a timeout per frame and a fail-safe value per signal. Read and
// checked against the compiled DBC and the model before a run; unit
// conversions (Pa <-> kPa, K <-> degC, kg <-> mg, 1 <-> %, ...) are fixed
// here so that the run only multiplies and adds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hilsim/can_bridge/dbc.hpp"
#include "hilsim/executive/coupling.hpp"

namespace hilsim::can_bridge {

// physical value in one unit = value in the other * scale + offset
struct Conversion {
  double scale = 1.0, offset = 0.0;
  double operator()(double v) const { return v * scale + offset; }
};

// Where a transmitted signal's value comes from.
struct TxSource {
  enum Kind : std::uint8_t { port, sim_time, overruns, failsafe_active, fault_active } kind = port;
  std::size_t partition = 0, output = 0;  // kind == port
  Conversion to_dbc;                      // model unit -> DBC unit
  std::string name;                       // "airpath/sensors.map", "bridge.sim_time"
};

struct TxFrame {
  const MessageCodec* message = nullptr;
  std::int64_t period_steps = 1;   // GenMsgCycleTime in communication steps
  std::vector<TxSource> signals;   // one per payload signal, in DBC order
};

struct RxSignal {
  std::size_t external = 0;  // CoupledSystem external input index
  Conversion to_model;       // DBC unit -> model unit
  double failsafe_dbc = 0.0; // in the DBC's unit
  bool hold = false;         // fail-safe: keep the last value
};

struct RxFrame {
  const MessageCodec* message = nullptr;
  double timeout_s = 0.0;    // simulated time without a valid frame
  std::vector<RxSignal> signals;  // one per payload signal, in DBC order
};

struct Bindings {
  std::string file;
  std::vector<TxFrame> transmit;
  std::vector<RxFrame> receive;

  // The IDs the socket must let in (its receive filter).
  std::vector<std::uint32_t> receive_ids() const;
};

// Reads a bindings file against `dbc` (which must be the DBC file the file
// names, unchanged since the build) and `system`. Throws config::ConfigError
// naming the file, line, key and what was expected.
Bindings load_bindings(const std::string& path, const Dbc& dbc, const executive::CoupledSystem& system);

// The conversion between two units of one quantity; throws
// std::invalid_argument when they measure different things.
Conversion unit_conversion(const std::string& from, const std::string& to);

}  // namespace hilsim::can_bridge
