// The message log a part fills on its worker and the logger thread reads
// while it runs (models/message_log.hpp).
#include "hilsim/models/message_log.hpp"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace hilsim::models {
namespace {

TEST(MessageLog, KeepsMessagesInOrderWithTheirTimeAndTruncatesLongOnes) {
  MessageLog log;
  log.set_time(0.25);
  log.record(MessageLog::warning, "logStatusWarning", "first");
  log.set_time(0.5);
  log.record(MessageLog::error, nullptr, std::string(500, 'x').c_str());
  ASSERT_EQ(log.published(), 2u);
  EXPECT_EQ(log[0].t_s, 0.25);
  EXPECT_EQ(log[0].status, MessageLog::warning);
  EXPECT_STREQ(log[0].category, "logStatusWarning");
  EXPECT_STREQ(log[0].text, "first");
  EXPECT_EQ(log[1].t_s, 0.5);
  EXPECT_STREQ(log[1].category, "");
  EXPECT_EQ(std::string(log[1].text), std::string(sizeof log[1].text - 1, 'x'));
  EXPECT_STREQ(MessageLog::status_name(log[1].status), "Error");
  EXPECT_STREQ(MessageLog::status_name(7), "?");
}

TEST(MessageLog, MessagesBeyondTheCapacityAreCountedNotKept) {
  MessageLog log;
  const std::size_t n = MessageLog::kCapacity + 44;
  for (std::size_t i = 0; i < n; ++i) log.record(MessageLog::ok, "", std::to_string(i).c_str());
  EXPECT_EQ(log.offered(), n);
  EXPECT_EQ(log.published(), MessageLog::kCapacity);
  EXPECT_EQ(log.dropped(), 44u);
  EXPECT_STREQ(log[MessageLog::kCapacity - 1].text, std::to_string(MessageLog::kCapacity - 1).c_str());
}

TEST(MessageLog, AReaderOnAnotherThreadSeesOnlyCompleteMessages) {
  MessageLog log;
  std::thread writer([&] {
    for (std::size_t i = 0; i < MessageLog::kCapacity; ++i) {
      log.set_time(static_cast<double>(i));
      log.record(MessageLog::ok, "c", std::to_string(i).c_str());
    }
  });
  std::size_t seen = 0;
  while (seen < MessageLog::kCapacity) {
    for (const std::size_t n = log.published(); seen < n; ++seen) {
      ASSERT_EQ(log[seen].t_s, static_cast<double>(seen));
      ASSERT_STREQ(log[seen].text, std::to_string(seen).c_str());
    }
  }
  writer.join();
}

}  // namespace
}  // namespace hilsim::models
