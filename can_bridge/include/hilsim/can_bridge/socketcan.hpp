// SocketCAN access (CAN_RAW). Opening checks, in order, that the kernel has
// SocketCAN, that the interface exists and that it can be bound, and says
// what to do when one of them fails: never a bare errno.
#pragma once

#include <stdexcept>
#include <string>

namespace hilsim::can_bridge {

class CanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bound, non-blocking CAN_RAW socket on one interface. Move-only.
class CanSocket {
 public:
  // Throws CanError with the reason and the remedy.
  static CanSocket open(const std::string& interface_name);

  CanSocket(CanSocket&& other) noexcept;
  CanSocket& operator=(CanSocket&& other) noexcept;
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;
  ~CanSocket();

  int fd() const { return fd_; }
  const std::string& interface_name() const { return name_; }

 private:
  CanSocket(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  int fd_ = -1;
  std::string name_;
};

}  // namespace hilsim::can_bridge
