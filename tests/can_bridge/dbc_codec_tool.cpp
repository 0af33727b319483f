// The compiled DBC codec on stdin/stdout, for the C <-> Python round trip
// (tests/can_bridge/test_dbc_round_trip.py). One command per line:
//   list                         -> one line per frame: NAME ID LENGTH CYCLE_MS DIRECTION SIGNAL...
//   encode FRAME COUNTER V1 V2 ..  -> 16 hex digits (the 8 data bytes)
//   decode FRAME HEX               -> CHECK COUNTER V1 V2 ... (CHECK: ok, wrong_length, bad_checksum, out_of_range)
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "hilsim/can_bridge/dbc.hpp"

using namespace hilsim::can_bridge;

namespace {

const char* check_name(FrameCheck c) {
  switch (c) {
    case FrameCheck::ok: return "ok";
    case FrameCheck::wrong_length: return "wrong_length";
    case FrameCheck::bad_checksum: return "bad_checksum";
    case FrameCheck::out_of_range: return "out_of_range";
  }
  return "?";
}

}  // namespace

int main() {
  const Dbc& dbc = compiled_dbc();
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream in(line);
    std::string cmd, name;
    in >> cmd;
    if (cmd == "list") {
      for (const MessageCodec& m : dbc.messages) {
        std::cout << m.name << " " << m.id << " " << int(m.length) << " " << m.cycle_ms << " "
                  << (m.direction == Direction::transmit ? "transmit" : "receive");
        for (const SignalInfo& s : m.signals) std::cout << " " << s.name;
        std::cout << "\n";
      }
      std::cout << "end" << std::endl;
      continue;
    }
    in >> name;
    const MessageCodec* m = dbc.find(name);
    if (!m) {
      std::cout << "error no frame " << name << std::endl;
      continue;
    }
    if (cmd == "encode") {
      unsigned counter = 0;
      in >> counter;
      std::vector<double> v(m->signals.size());
      for (double& x : v) in >> x;
      std::array<std::uint8_t, 8> data{};
      encode_frame(*m, v.data(), static_cast<std::uint8_t>(counter), data);
      for (std::uint8_t b : data) std::printf("%02x", b);
      std::printf("\n");
      std::fflush(stdout);
    } else if (cmd == "decode") {
      std::string hex;
      in >> hex;
      std::vector<std::uint8_t> data;
      for (std::size_t i = 0; i + 1 < hex.size(); i += 2) data.push_back(static_cast<std::uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
      std::vector<double> v(m->signals.size());
      const DecodedFrame d = decode_frame(*m, data.data(), data.size(), v.data());
      std::printf("%s %u", check_name(d.check), d.counter);
      for (double x : v) std::printf(" %.17g", x);
      std::printf("\n");
      std::fflush(stdout);
    } else {
      std::cout << "error unknown command " << cmd << std::endl;
    }
  }
}
