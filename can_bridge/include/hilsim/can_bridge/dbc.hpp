// The frame contract, configs/engine.dbc, as compiled into this binary:
// cantools generates the bit packing at build time, the table generator
// (can_bridge/codegen/dbc_table.py) one MessageCodec per frame over it.
// Every frame carries a 4-bit rolling Counter and a Checksum in byte 7:
// CRC-8 SAE J1850 over the frame ID's low byte and data bytes 0..6 (the
// DBC's file comment says the same; ecu_stub implements it in Python).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace hilsim::can_bridge {

// Most payload signals in one frame (the generated table asserts it).
inline constexpr std::size_t kMaxSignals = 32;

// A payload signal (Counter and Checksum are handled by the codec).
struct SignalInfo {
  std::string_view name, unit;
  double scale, offset;      // physical = raw * scale + offset
  double minimum, maximum;   // physical range from the DBC
  double raw_limit;          // the raw value with every (value) bit set, physical: past `maximum` if room is left
};

enum class Direction { transmit, receive };  // seen from the simulator

struct MessageCodec {
  std::string_view name;
  std::uint32_t id;
  bool extended;
  std::uint8_t length;
  std::uint32_t cycle_ms;  // GenMsgCycleTime
  Direction direction;
  std::span<const SignalInfo> signals;
  // Generated: physical payload values (in `signals` order) to bytes.
  void (*encode)(const double* value, std::uint8_t counter, std::uint8_t checksum, std::uint8_t* data);
  // Generated: bytes to physical values; in_range[i] compares the raw value
  // with the DBC range.
  bool (*decode)(const std::uint8_t* data, double* value, bool* in_range, std::uint8_t* counter,
                 std::uint8_t* checksum);
  // Generated: the Counter of packed bytes, read and rewritten.
  std::uint8_t (*counter)(const std::uint8_t* data);
  void (*set_counter)(std::uint8_t* data, std::uint8_t counter);
};

struct Dbc {
  std::string_view file_name;  // as it was when the build generated the code
  std::uint64_t fnv1a64;       // of that file's bytes
  std::span<const MessageCodec> messages;

  const MessageCodec* find(std::string_view name) const;
};

// The DBC this binary was built from (generated code).
const Dbc& compiled_dbc();

// FNV-1a (64 bit) of a file's bytes; throws std::runtime_error if unreadable.
std::uint64_t fnv1a64_of_file(const std::string& path);

// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, final XOR 0xFF) of the ID's low
// byte followed by `bytes`.
std::uint8_t frame_checksum(std::uint32_t id, std::span<const std::uint8_t> bytes);

// A frame's payload with its counter and checksum filled in.
void encode_frame(const MessageCodec& m, const double* value, std::uint8_t counter,
                  std::array<std::uint8_t, 8>& data);

// A frame's payload with another counter, its checksum right or wrong as
// it was (a fault on a received frame changes the counter, nothing else).
void set_frame_counter(const MessageCodec& m, std::array<std::uint8_t, 8>& data, std::uint8_t counter);

// What decode_frame found wrong, if anything (the first problem wins in this
// order: length, checksum, range).
enum class FrameCheck { ok, wrong_length, bad_checksum, out_of_range };

struct DecodedFrame {
  FrameCheck check = FrameCheck::ok;
  std::uint8_t counter = 0;
  std::size_t out_of_range_signal = 0;  // valid with out_of_range
};

// Decodes and checks `length` received bytes into `value` (one per signal).
DecodedFrame decode_frame(const MessageCodec& m, const std::uint8_t* data, std::size_t length, double* value);

}  // namespace hilsim::can_bridge
