#include "hilsim/executive/timing_stats.hpp"

#include <gtest/gtest.h>

namespace hilsim::executive {
namespace {

TEST(DurationStats, MinMaxMeanAreExact) {
  DurationStats s;
  for (std::int64_t v : {500, 1500, 100000}) s.record(v);
  EXPECT_EQ(s.count(), 3u);
  EXPECT_EQ(s.min_ns(), 500);
  EXPECT_EQ(s.max_ns(), 100000);
  EXPECT_DOUBLE_EQ(s.mean_ns(), 34000.0);
}

TEST(DurationStats, PercentilesAreWithinTheBucketResolution) {
  DurationStats s;
  for (std::int64_t v = 1; v <= 100000; ++v) s.record(v * 100);  // 100 ns .. 10 ms
  for (double q : {0.5, 0.99, 0.999}) {
    const double exact = q * 100000 * 100;
    EXPECT_NEAR(static_cast<double>(s.percentile_ns(q)), exact, exact * 0.017) << q;
  }
  EXPECT_EQ(s.percentile_ns(1.0), 10'000'000);
}

TEST(DurationStats, OneRareOutlierShowsInMaxAndTheTopPercentileOnly) {
  DurationStats s;
  for (int i = 0; i < 9999; ++i) s.record(20'000);
  s.record(5'000'000);
  EXPECT_LE(s.percentile_ns(0.999), 20'400);
  EXPECT_EQ(s.max_ns(), 5'000'000);
  std::uint64_t total = 0;
  for (const auto& b : s.nonempty_bins()) total += b.count;
  EXPECT_EQ(total, 10000u);
}

}  // namespace
}  // namespace hilsim::executive
