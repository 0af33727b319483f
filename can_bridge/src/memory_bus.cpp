#include "hilsim/can_bridge/memory_bus.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace hilsim::can_bridge {

class MemoryBus::Endpoint final : public CanTransport {
 public:
  Endpoint(MemoryBus& bus, std::optional<std::vector<std::uint32_t>> only_ids)
      : bus_(bus), only_ids_(std::move(only_ids)), event_fd_(eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
    if (event_fd_ < 0) throw CanError(std::string("eventfd for the in-memory bus: ") + std::strerror(errno));
  }
  ~Endpoint() override {
    {
      std::lock_guard<std::mutex> lock(bus_.endpoints_mutex_);
      auto& e = bus_.endpoints_;
      e.erase(std::remove(e.begin(), e.end(), this), e.end());
    }
    close(event_fd_);
  }

  SendResult send(const can_frame& frame) noexcept override {
    bus_.deliver(this, frame);
    return SendResult::sent;
  }
  bool receive(ReceivedFrame& out) noexcept override {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (queue_.empty()) {
      std::uint64_t drained;
      [[maybe_unused]] ssize_t n = read(event_fd_, &drained, sizeof drained);  // nothing queued: not readable
      return false;
    }
    out = queue_.front();
    queue_.pop_front();
    return true;
  }
  int last_error() const override { return 0; }
  int fd() const override { return event_fd_; }
  const std::string& interface_name() const override { return bus_.name_; }

  // Queues `frame` if the filter takes it (error frames always).
  void offer(const can_frame& frame) {
    const bool error = frame.can_id & CAN_ERR_FLAG;
    if (!error && only_ids_ &&
        std::find(only_ids_->begin(), only_ids_->end(), frame.can_id & CAN_SFF_MASK) == only_ids_->end())
      return;
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);  // as SO_TIMESTAMPNS stamps
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back({frame, static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec, 0});
    const std::uint64_t one = 1;
    [[maybe_unused]] ssize_t n = write(event_fd_, &one, sizeof one);
  }

 private:
  MemoryBus& bus_;
  std::optional<std::vector<std::uint32_t>> only_ids_;
  int event_fd_;
  std::mutex queue_mutex_;
  std::deque<ReceivedFrame> queue_;
};

std::unique_ptr<CanTransport> MemoryBus::open(std::optional<std::span<const std::uint32_t>> only_ids) {
  std::optional<std::vector<std::uint32_t>> ids;
  if (only_ids) ids.emplace(only_ids->begin(), only_ids->end());
  auto e = std::make_unique<Endpoint>(*this, std::move(ids));
  std::lock_guard<std::mutex> lock(endpoints_mutex_);
  endpoints_.push_back(e.get());
  return e;
}

void MemoryBus::deliver(const Endpoint* from, const can_frame& frame) {
  std::lock_guard<std::mutex> lock(endpoints_mutex_);
  for (Endpoint* e : endpoints_)
    if (e != from) e->offer(frame);
}

}  // namespace hilsim::can_bridge
