// An in-memory CAN bus: every frame one endpoint sends reaches every other
// endpoint whose filter takes it, as on a virtual bus. For host tests (the
// bridge's timeouts, malformed frames, fail-safes and recovery) and runs
// without a kernel CAN stack. Each endpoint's queue is guarded by a mutex
// that only the endpoints' own threads take, and an eventfd makes it
// pollable like a socket; none of it is on a worker's periodic path.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "hilsim/can_bridge/socketcan.hpp"

namespace hilsim::can_bridge {

class MemoryBus {
 public:
  explicit MemoryBus(std::string name = "membus0") : name_(std::move(name)) {}

  // A new endpoint; `only_ids` as for CanSocket::open (error frames always
  // arrive). The endpoint must not outlive the bus.
  std::unique_ptr<CanTransport> open(std::optional<std::span<const std::uint32_t>> only_ids = std::nullopt);

 private:
  class Endpoint;
  void deliver(const Endpoint* from, const can_frame& frame);

  std::string name_;
  std::mutex endpoints_mutex_;
  std::vector<Endpoint*> endpoints_;
};

}  // namespace hilsim::can_bridge
