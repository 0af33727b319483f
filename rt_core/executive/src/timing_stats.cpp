#include "hilsim/executive/timing_stats.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace hilsim::executive {

int DurationStats::bucket(std::int64_t ns) {
  if (ns < 0) ns = 0;
  if (ns < kLinear * kLinearWidth) return static_cast<int>(ns / kLinearWidth);
  const auto v = static_cast<std::uint64_t>(ns);
  const int octave = std::bit_width(v) - 1 - 10;  // v in [2^(10+octave), 2^(11+octave))
  if (octave >= kOctaves) return kBuckets - 1;
  const int sub = static_cast<int>((v >> (10 + octave - 6)) & (kSubBuckets - 1));
  return kLinear + octave * kSubBuckets + sub;
}

std::int64_t DurationStats::bucket_lo(int b) {
  if (b < kLinear) return static_cast<std::int64_t>(b) * kLinearWidth;
  if (b >= kBuckets - 1) return std::int64_t{1} << (10 + kOctaves);
  const int octave = (b - kLinear) / kSubBuckets, sub = (b - kLinear) % kSubBuckets;
  return (std::int64_t{1} << (10 + octave)) + (static_cast<std::int64_t>(sub) << (10 + octave - 6));
}

std::int64_t DurationStats::bucket_hi(int b) {
  if (b >= kBuckets - 1) return INT64_MAX;
  return bucket_lo(b + 1);
}

void DurationStats::record(std::int64_t ns) {
  ++counts_[static_cast<std::size_t>(bucket(ns))];
  if (count_ == 0 || ns < min_) min_ = ns;
  if (count_ == 0 || ns > max_) max_ = ns;
  sum_ += ns;
  ++count_;
}

std::int64_t DurationStats::percentile_ns(double q) const {
  if (count_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[static_cast<std::size_t>(b)];
    if (seen >= std::max<std::uint64_t>(rank, 1)) return std::min(bucket_hi(b), max_);
  }
  return max_;
}

std::vector<DurationStats::Bin> DurationStats::nonempty_bins() const {
  std::vector<Bin> bins;
  for (int b = 0; b < kBuckets; ++b)
    if (counts_[static_cast<std::size_t>(b)])
      bins.push_back({bucket_lo(b), bucket_hi(b), counts_[static_cast<std::size_t>(b)]});
  return bins;
}

}  // namespace hilsim::executive
