#include "hilsim/can_bridge/dbc.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace hilsim::can_bridge {

const MessageCodec* Dbc::find(std::string_view name) const {
  for (const MessageCodec& m : messages)
    if (m.name == name) return &m;
  return nullptr;
}

std::uint64_t fnv1a64_of_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (int c; (c = std::fgetc(f)) != EOF;) h = (h ^ static_cast<std::uint8_t>(c)) * 0x100000001B3ull;
  std::fclose(f);
  return h;
}

std::uint8_t frame_checksum(std::uint32_t id, std::span<const std::uint8_t> bytes) {
  auto step = [](std::uint8_t crc, std::uint8_t byte) {
    crc ^= byte;
    for (int bit = 0; bit < 8; ++bit) crc = static_cast<std::uint8_t>(crc & 0x80 ? (crc << 1) ^ 0x1D : crc << 1);
    return crc;
  };
  std::uint8_t crc = step(0xFF, static_cast<std::uint8_t>(id & 0xFF));
  for (std::uint8_t b : bytes) crc = step(crc, b);
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

void encode_frame(const MessageCodec& m, const double* value, std::uint8_t counter,
                  std::array<std::uint8_t, 8>& data) {
  // The checksum covers the packed bytes 0..6, so pack, sum, pack again.
  m.encode(value, counter, 0, data.data());
  m.encode(value, counter, frame_checksum(m.id, std::span(data).first(7)), data.data());
}

void set_frame_counter(const MessageCodec& m, std::array<std::uint8_t, 8>& data, std::uint8_t counter) {
  const auto wrong = static_cast<std::uint8_t>(data[7] ^ frame_checksum(m.id, std::span(data).first(7)));
  m.set_counter(data.data(), counter);
  data[7] = static_cast<std::uint8_t>(frame_checksum(m.id, std::span(data).first(7)) ^ wrong);
}

DecodedFrame decode_frame(const MessageCodec& m, const std::uint8_t* data, std::size_t length, double* value) {
  DecodedFrame d;
  if (length != m.length) {
    d.check = FrameCheck::wrong_length;
    return d;
  }
  std::array<bool, kMaxSignals> in_range{};
  std::uint8_t checksum = 0;
  m.decode(data, value, in_range.data(), &d.counter, &checksum);
  if (checksum != frame_checksum(m.id, std::span(data, 7))) {
    d.check = FrameCheck::bad_checksum;
    return d;
  }
  for (std::size_t i = 0; i < m.signals.size(); ++i)
    if (!in_range[i]) {
      d.check = FrameCheck::out_of_range;
      d.out_of_range_signal = i;
      return d;
    }
  return d;
}

}  // namespace hilsim::can_bridge
