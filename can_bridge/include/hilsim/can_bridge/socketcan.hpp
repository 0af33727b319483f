// SocketCAN access (CAN_RAW), after can-utils' candump/cansend: one
// non-blocking socket bound to one interface, receive filters on the IDs the
// caller wants, error frames enabled, kernel receive timestamps
// (SO_TIMESTAMPNS) and the kernel's drop counter (SO_RXQ_OVFL). Opening
// checks, in order, that the kernel has SocketCAN, that the interface exists
// and that it can be bound, and says what to do when one of them fails:
// never a bare errno. send() and receive() never block and never allocate.
#pragma once

#include <linux/can.h>

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>

#include "hilsim/executive/environment_error.hpp"

namespace hilsim::can_bridge {

// The interface cannot be used (missing, down, no permission): the environment's fault.
class CanError : public executive::EnvironmentError {
 public:
  using executive::EnvironmentError::EnvironmentError;
};

enum class SendResult {
  sent,
  queue_full,  // ENOBUFS / EAGAIN: the interface's queue is full, frame dropped
  failed,      // anything else (interface down, ...): frame dropped
};

struct ReceivedFrame {
  can_frame frame;
  std::int64_t kernel_time_ns;  // SO_TIMESTAMPNS (CLOCK_REALTIME), 0 if absent
  std::uint32_t kernel_drops;   // SO_RXQ_OVFL: frames the kernel dropped so far
};

// What the bridge sends and receives through (after python-can's BusABC):
// SocketCAN in production and in the guest tests, an in-memory bus
// (memory_bus.hpp) for host tests. send() and receive() never block.
class CanTransport {
 public:
  virtual ~CanTransport() = default;
  virtual SendResult send(const can_frame& frame) noexcept = 0;
  // The next queued frame, or false when none is queued (or the transport
  // failed: last_error() then says why).
  virtual bool receive(ReceivedFrame& out) noexcept = 0;
  virtual int last_error() const = 0;
  // Readable (poll) when a frame may be queued.
  virtual int fd() const = 0;
  virtual const std::string& interface_name() const = 0;
};

// A bound, non-blocking CAN_RAW socket on one interface. Move-only.
class CanSocket final : public CanTransport {
 public:
  // `only_ids`: receive just these standard-format IDs (data frames; an
  // empty span receives no data frames); nullopt receives everything.
  // Error frames are always received. Throws CanError with the reason and
  // the remedy.
  static CanSocket open(const std::string& interface_name,
                        std::optional<std::span<const std::uint32_t>> only_ids = std::nullopt);

  CanSocket(CanSocket&& other) noexcept;
  CanSocket& operator=(CanSocket&& other) noexcept;
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  ~CanSocket() override;

  SendResult send(const can_frame& frame) noexcept override;
  bool receive(ReceivedFrame& out) noexcept override;
  int last_error() const override { return last_error_; }
  int fd() const override { return fd_; }
  const std::string& interface_name() const override { return name_; }

 private:
  CanSocket(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  int fd_ = -1;
  int last_error_ = 0;
  std::string name_;
};

}  // namespace hilsim::can_bridge
