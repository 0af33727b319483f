// Streaming statistics of a duration (ns): count, min, max, mean and a
// log-linear histogram for percentiles. Fixed size from construction, so
// recording a sample in the real-time loop never allocates.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace hilsim::executive {

class DurationStats {
 public:
  // Buckets: [0, 1024 ns) in 8 ns steps, then 64 buckets per factor of
  // two up to 2^34 ns (17 s): a percentile is exact to about 1.6 %.
  static constexpr int kSubBuckets = 64;
  static constexpr int kOctaves = 24;      // 2^10 ns .. 2^34 ns
  static constexpr int kLinearWidth = 8;   // ns
  static constexpr int kLinear = 128;      // 128 * 8 ns = 2^10 ns
  static constexpr int kBuckets = kLinear + kOctaves * kSubBuckets + 1;

  void record(std::int64_t ns);

  std::uint64_t count() const { return count_; }
  std::int64_t min_ns() const { return count_ ? min_ : 0; }
  std::int64_t max_ns() const { return max_; }
  double mean_ns() const { return count_ ? static_cast<double>(sum_) / static_cast<double>(count_) : 0.0; }
  // The q-quantile (0..1), as the upper edge of its bucket, clipped to max.
  std::int64_t percentile_ns(double q) const;

  struct Bin {
    std::int64_t lo_ns, hi_ns;
    std::uint64_t count;
  };
  std::vector<Bin> nonempty_bins() const;  // for reports, not the RT path

 private:
  static int bucket(std::int64_t ns);
  static std::int64_t bucket_lo(int b);
  static std::int64_t bucket_hi(int b);

  std::array<std::uint64_t, kBuckets> counts_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ = 0, max_ = 0;
  __int128 sum_ = 0;
};

}  // namespace hilsim::executive
