#include "hilsim/can_bridge/dbc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "source_tree.hpp"

namespace hilsim::can_bridge {
namespace {

TEST(FrameChecksum, IsCrc8SaeJ1850) {
  // The catalogue check value of CRC-8/SAE-J1850 for "123456789" is 0x4B;
  // the ID's low byte is the first byte summed.
  const std::string rest = "23456789";
  EXPECT_EQ(frame_checksum('1', std::span(reinterpret_cast<const std::uint8_t*>(rest.data()), rest.size())), 0x4B);
}

TEST(CompiledDbc, IsTheShippedFileWithEveryFrameTheContractNames) {
  const Dbc& dbc = compiled_dbc();
  EXPECT_EQ(dbc.file_name, "engine.dbc");
  EXPECT_EQ(dbc.fnv1a64, fnv1a64_of_file(testing::source_path("configs/engine.dbc")));
  for (const char* name : {"ENG_Speed", "ENG_Torque", "ENG_Intake", "ENG_Lambda", "ENG_Exhaust", "ENG_Actuators",
                           "ENG_Status"}) {
    const MessageCodec* m = dbc.find(name);
    ASSERT_NE(m, nullptr) << name;
    EXPECT_EQ(m->direction, Direction::transmit) << name;
  }
  for (const char* name : {"ECU_Airpath", "ECU_Ignition", "ECU_Fuel"}) {
    const MessageCodec* m = dbc.find(name);
    ASSERT_NE(m, nullptr) << name;
    EXPECT_EQ(m->direction, Direction::receive) << name;
    EXPECT_EQ(m->cycle_ms, 10u) << name;
  }
  EXPECT_EQ(dbc.find("ENG_Status")->cycle_ms, 100u);
  EXPECT_EQ(dbc.find("nope"), nullptr);
}

// Every frame, every signal: mid-range values come back within half a
// quantum (the generated code rounds), with the counter.
TEST(FrameCodec, EveryFrameRoundTripsItsSignalsAndCounter) {
  for (const MessageCodec& m : compiled_dbc().messages) {
    std::vector<double> in, out(m.signals.size());
    for (std::size_t i = 0; i < m.signals.size(); ++i) {
      const SignalInfo& s = m.signals[i];
      // Spread over [0.3, 0.9) of the range, however many signals the frame has.
      in.push_back(s.minimum + (s.maximum - s.minimum) * (0.3 + 0.6 * static_cast<double>(i) / static_cast<double>(m.signals.size())));
    }
    for (std::uint8_t counter : {0, 7, 15}) {
      std::array<std::uint8_t, 8> data{};
      encode_frame(m, in.data(), counter, data);
      const DecodedFrame d = decode_frame(m, data.data(), data.size(), out.data());
      EXPECT_EQ(d.check, FrameCheck::ok) << m.name;
      EXPECT_EQ(d.counter, counter) << m.name;
      for (std::size_t i = 0; i < in.size(); ++i)
        EXPECT_NEAR(out[i], in[i], m.signals[i].scale / 2 * (1 + 1e-9)) << m.name << "." << m.signals[i].name;
    }
  }
}

class BadFrame : public ::testing::Test {
 protected:
  void SetUp() override {
    values_ = {30.0, 100.0, 10.0, 5.0};  // ECU_Airpath
    encode_frame(m_, values_.data(), 1, data_);
  }
  DecodedFrame decode(std::size_t length) {
    std::vector<double> out(4);
    return decode_frame(m_, data_.data(), length, out.data());
  }
  const MessageCodec& m_ = *compiled_dbc().find("ECU_Airpath");
  std::vector<double> values_;
  std::array<std::uint8_t, 8> data_{};
};

TEST_F(BadFrame, AWrongLengthIsCaughtFirst) {
  EXPECT_EQ(decode(8).check, FrameCheck::ok);
  EXPECT_EQ(decode(7).check, FrameCheck::wrong_length);
  EXPECT_EQ(decode(0).check, FrameCheck::wrong_length);
}

TEST_F(BadFrame, AnyFlippedBitFailsTheChecksum) {
  for (std::size_t bit = 0; bit < 64; ++bit) {
    data_[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    EXPECT_EQ(decode(8).check, FrameCheck::bad_checksum) << "bit " << bit;
    data_[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
  }
}

TEST_F(BadFrame, AValueBeyondTheDbcRangeIsNamed) {
  values_[1] = 150.0;  // WastegateCmd, range [0, 100] %, fits the 16 raw bits
  encode_frame(m_, values_.data(), 1, data_);
  const DecodedFrame d = decode(8);
  EXPECT_EQ(d.check, FrameCheck::out_of_range);
  EXPECT_EQ(m_.signals[d.out_of_range_signal].name, "WastegateCmd");
}

}  // namespace
}  // namespace hilsim::can_bridge
