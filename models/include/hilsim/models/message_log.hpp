// What a part says while it runs (an FMU's logger callback): messages in a
// buffer sized once, filled in order and never overwritten, by the one
// thread that runs the part. A message below published() is complete and
// stays as it is, so another thread (the LCM logger's) reads it while the
// part runs; messages beyond the capacity are counted, not kept. record()
// neither allocates, blocks nor does I/O: it is called on a worker.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <cstddef>

namespace hilsim::models {

class MessageLog {
 public:
  // FMI's statuses, the same numbers in FMI 2 and FMI 3.
  enum Status : int { ok = 0, warning = 1, discard = 2, error = 3, fatal = 4 };
  struct Message {
    double t_s;  // simulated time of the call that logged it
    int status;
    char category[32];
    char text[224];
  };
  static constexpr std::size_t kCapacity = 256;

  // The time stamped on the messages that follow.
  void set_time(double t_s) { now_s_ = t_s; }
  // Truncates category and text to their fields.
  void record(int status, const char* category, const char* text);

  std::size_t offered() const { return offered_.load(std::memory_order_acquire); }
  std::size_t published() const { return std::min(offered(), kCapacity); }
  std::size_t dropped() const { return offered() - published(); }
  const Message& operator[](std::size_t i) const { return messages_[i]; }  // i < published()

  // "OK", "Warning", "Discard", "Error", "Fatal" ("?" for another number).
  static const char* status_name(int status);

 private:
  std::array<Message, kCapacity> messages_{};
  std::atomic<std::size_t> offered_{0};
  double now_s_ = 0.0;
};

}  // namespace hilsim::models
