#include "hilsim/models/message_log.hpp"

#include <cstdio>

namespace hilsim::models {

void MessageLog::record(int status, const char* category, const char* text) {
  // One writer: the count is published after the message it counts.
  const std::size_t n = offered_.load(std::memory_order_relaxed);
  if (n < kCapacity) {
    Message& m = messages_[n];
    m.t_s = now_s_;
    m.status = status;
    std::snprintf(m.category, sizeof m.category, "%s", category ? category : "");
    std::snprintf(m.text, sizeof m.text, "%s", text ? text : "");
  }
  offered_.store(n + 1, std::memory_order_release);
}

const char* MessageLog::status_name(int status) {
  static const char* const names[] = {"OK", "Warning", "Discard", "Error", "Fatal"};
  return status >= 0 && status <= 4 ? names[status] : "?";
}

}  // namespace hilsim::models
