#include "hilsim/fmu/value.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <limits>

namespace hilsim::fmu {
namespace {

constexpr Type kIntegers[] = {Type::int8, Type::uint8, Type::int16, Type::uint16,
                              Type::int32, Type::uint32, Type::int64, Type::uint64};

// Each integer type's limits as numeric_limits has them, as text.
template <class T>
std::string range_of() {
  return "an integer in [" + std::to_string(std::numeric_limits<T>::min()) + ", " +
         std::to_string(std::numeric_limits<T>::max()) + "]";
}

TEST(Value, IntegerRangesAreTheCTypes) {
  EXPECT_EQ(port_range(Type::int8), range_of<std::int8_t>());
  EXPECT_EQ(port_range(Type::uint8), range_of<std::uint8_t>());
  EXPECT_EQ(port_range(Type::int16), range_of<std::int16_t>());
  EXPECT_EQ(port_range(Type::uint16), range_of<std::uint16_t>());
  EXPECT_EQ(port_range(Type::int32), range_of<std::int32_t>());
  EXPECT_EQ(port_range(Type::uint32), range_of<std::uint32_t>());
  EXPECT_EQ(port_range(Type::int64), range_of<std::int64_t>());
  EXPECT_EQ(port_range(Type::uint64), range_of<std::uint64_t>());
  EXPECT_EQ(port_range(Type::float32), std::string("a number within +-3.40282347e+38"));
  EXPECT_EQ(port_range(Type::float64), std::string(""));
}

TEST(Value, APortDoubleFitsAnIntegerTypeOnlyAsOneOfItsIntegers) {
  EXPECT_TRUE(fits(Type::int8, -128) && fits(Type::int8, 127));
  EXPECT_FALSE(fits(Type::int8, -129) || fits(Type::int8, 128) || fits(Type::int8, 2.5));
  EXPECT_TRUE(fits(Type::uint8, 255) && !fits(Type::uint8, -1) && !fits(Type::uint8, 256));
  EXPECT_TRUE(fits(Type::uint32, 4294967295.0) && !fits(Type::uint32, 4294967296.0));
  // 2^63 and 2^64 are the first doubles past the 64-bit ranges; the largest doubles below them fit.
  EXPECT_TRUE(fits(Type::int64, -0x1p63) && fits(Type::int64, 0x1p63 - 1024) && !fits(Type::int64, 0x1p63));
  EXPECT_TRUE(fits(Type::uint64, 0x1p64 - 2048) && !fits(Type::uint64, 0x1p64));
  for (Type t : kIntegers) {
    EXPECT_FALSE(fits(t, std::numeric_limits<double>::quiet_NaN()));
    EXPECT_FALSE(fits(t, std::numeric_limits<double>::infinity()));
  }
}

TEST(Value, Float32TakesTheNearestFloatWithinItsRange) {
  EXPECT_TRUE(fits(Type::float32, 0.1) && fits(Type::float32, FLT_MAX) && fits(Type::float32, -FLT_MAX));
  EXPECT_FALSE(fits(Type::float32, 1e39) || fits(Type::float32, -1e39));
  EXPECT_TRUE(fits(Type::float32, std::numeric_limits<double>::infinity()));  // a float has infinities too
  Value v;
  ASSERT_EQ(read_value(Type::float32, "0.1", v), "");
  EXPECT_EQ(std::get<double>(v), static_cast<double>(0.1f));
  EXPECT_EQ(to_text(Type::float32, v), "0.1");
  EXPECT_EQ(read_value(Type::float32, "1e39", v), "expected a number within +-3.40282347e+38");
}

TEST(Value, ReadsIntegersExactlyAndRefusesWhatDoesNotFit) {
  Value v;
  ASSERT_EQ(read_value(Type::int64, "9007199254740993", v), "");  // 2^53 + 1: no double holds it
  EXPECT_EQ(std::get<std::int64_t>(v), 9007199254740993);
  EXPECT_EQ(to_text(Type::int64, v), "9007199254740993");
  EXPECT_EQ(port_value(v), std::nullopt);
  ASSERT_EQ(read_value(Type::uint64, "18446744073709551615", v), "");
  EXPECT_EQ(std::get<std::uint64_t>(v), std::numeric_limits<std::uint64_t>::max());
  ASSERT_EQ(read_value(Type::int8, "1e2", v), "");  // an integer written as a decimal
  EXPECT_EQ(std::get<std::int64_t>(v), 100);
  ASSERT_EQ(read_value(Type::int32, "+7", v), "");
  EXPECT_EQ(port_value(v), 7.0);
  EXPECT_EQ(read_value(Type::int8, "128", v), "expected an integer in [-128, 127]");
  EXPECT_EQ(read_value(Type::uint8, "-1", v), "expected an integer in [0, 255]");
  EXPECT_EQ(read_value(Type::int16, "2.5", v), "expected an integer in [-32768, 32767]");
  EXPECT_EQ(read_value(Type::int32, "x", v), "expected an integer in [-2147483648, 2147483647]");
  EXPECT_EQ(read_value(Type::uint64, "18446744073709551616", v), "expected an integer in [0, 18446744073709551615]");
}

TEST(Value, ReadsBooleansTextAndBytes) {
  Value v;
  ASSERT_EQ(read_value(Type::boolean, "true", v), "");
  EXPECT_EQ(port_value(v), 1.0);
  ASSERT_EQ(read_value(Type::boolean, "0", v), "");
  EXPECT_EQ(to_text(Type::boolean, v), "false");
  EXPECT_EQ(read_value(Type::boolean, "yes", v), "expected true or false");
  ASSERT_EQ(read_value(Type::string, "a b: c", v), "");
  EXPECT_EQ(std::get<std::string>(v), "a b: c");
  EXPECT_EQ(port_value(v), std::nullopt);
  ASSERT_EQ(read_value(Type::binary, "C0ffee00", v), "");
  EXPECT_EQ(std::get<std::string>(v), std::string("\xc0\xff\xee\x00", 4));
  EXPECT_EQ(to_text(Type::binary, v), "c0ffee00");
  ASSERT_EQ(read_value(Type::binary, "", v), "");
  EXPECT_EQ(std::get<std::string>(v), "");
  EXPECT_EQ(read_value(Type::binary, "abc", v), "expected hex digits, two a byte (\"c0ffee\")");
  EXPECT_EQ(read_value(Type::binary, "zz", v), "expected hex digits, two a byte (\"c0ffee\")");
}

TEST(Value, AnFmusIntegerReachesAPortOnlyWhereADoubleHoldsIt) {
  double out = 0;
  EXPECT_TRUE(to_port(std::int64_t{1} << 53, out) && out == 0x1p53);
  EXPECT_FALSE(to_port((std::int64_t{1} << 53) + 1, out));
  EXPECT_TRUE(to_port(std::numeric_limits<std::int64_t>::min(), out) && out == -0x1p63);
  EXPECT_FALSE(to_port(std::numeric_limits<std::int64_t>::max(), out));  // rounds to 2^63
  EXPECT_TRUE(to_port(std::uint64_t{1} << 63, out) && out == 0x1p63);
  EXPECT_FALSE(to_port(std::numeric_limits<std::uint64_t>::max(), out));  // rounds to 2^64
  EXPECT_TRUE(to_port(std::int8_t{-128}, out) && out == -128);
  EXPECT_TRUE(to_port(0.1f, out) && out == static_cast<double>(0.1f));
}

}  // namespace
}  // namespace hilsim::fmu
