#include "hilsim/executive/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace hilsim::executive {
namespace {

bool push(SpscRing& ring, double v) {
  std::span<double> slot = ring.claim();
  if (slot.empty()) return false;
  slot[0] = v;
  slot[1] = -v;
  ring.commit();
  return true;
}

TEST(SpscRing, RefusesWhenFullAndKeepsOrderAcrossTheWrap) {
  SpscRing ring(3, 2);
  EXPECT_TRUE(ring.front().empty());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(push(ring, i));
  EXPECT_FALSE(push(ring, 3)) << "a full ring must refuse, not overwrite";
  EXPECT_EQ(ring.size(), 3u);
  double next = 0;
  for (int round = 0; round < 5; ++round) {  // wraps several times
    ASSERT_EQ(ring.front()[0], next);
    EXPECT_EQ(ring.front()[1], -next);
    ring.pop();
    ++next;
    EXPECT_TRUE(push(ring, next + 2));
  }
  EXPECT_EQ(ring.size(), 3u);
}

TEST(SpscRing, AConsumerThreadSeesEveryAcceptedRecordOnceInOrder) {
  SpscRing ring(64, 2);
  constexpr int kRecords = 200000;
  std::atomic<bool> done{false};
  std::vector<double> seen;
  seen.reserve(kRecords);
  std::thread consumer([&] {
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      for (auto r = ring.front(); !r.empty(); ring.pop(), r = ring.front()) {
        EXPECT_EQ(r[1], -r[0]);  // never a half-written record
        seen.push_back(r[0]);
      }
      if (finished) break;
    }
  });
  std::vector<double> accepted;
  accepted.reserve(kRecords);
  for (int i = 0; i < kRecords; ++i)
    if (push(ring, i)) accepted.push_back(i);
  done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_EQ(seen, accepted);
  EXPECT_GT(accepted.size(), 0u);
}

TEST(SpscRing, RejectsAZeroSize) {
  EXPECT_THROW(SpscRing(0, 2), std::invalid_argument);
  EXPECT_THROW(SpscRing(2, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hilsim::executive
