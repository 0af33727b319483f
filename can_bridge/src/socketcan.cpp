#include "hilsim/can_bridge/socketcan.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace hilsim::can_bridge {

namespace {

std::string vcan_help(const std::string& ifname) {
  return "on a Linux host: 'modprobe vcan && ip link add dev " + ifname +
         " type vcan && ip link set up " + ifname +
         "' (a real interface: 'ip link set " + ifname + " up type can bitrate 500000')";
}

}  // namespace

CanSocket CanSocket::open(const std::string& ifname) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ)
    throw CanError("CAN interface name '" + ifname + "' is empty or longer than " +
                   std::to_string(IFNAMSIZ - 1) + " characters");
  int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    int err = errno;
    if (err == EAFNOSUPPORT)
      throw CanError("this kernel has no SocketCAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): " +
                     std::string(std::strerror(err)) +
                     "). Run it inside the qemu guest harness, tools/vcan_guest.sh -- COMMAND "
                     "(README, 'CAN on a Linux host'), or " + vcan_help(ifname));
    throw CanError("socket(PF_CAN, SOCK_RAW, CAN_RAW): " + std::string(std::strerror(err)));
  }
  unsigned index = if_nametoindex(ifname.c_str());
  if (index == 0) {
    int err = errno;
    ::close(fd);
    throw CanError("no network interface '" + ifname + "' (if_nametoindex: " +
                   std::strerror(err) + "); create it " + vcan_help(ifname));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    int err = errno;
    ::close(fd);
    throw CanError("bind to CAN interface '" + ifname + "': " + std::strerror(err) +
                   (err == ENETDOWN ? " (bring it up: 'ip link set up " + ifname + "')" : ""));
  }
  return CanSocket(fd, ifname);
}

CanSocket::CanSocket(CanSocket&& o) noexcept : fd_(std::exchange(o.fd_, -1)), name_(std::move(o.name_)) {}

CanSocket& CanSocket::operator=(CanSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    name_ = std::move(o.name_);
  }
  return *this;
}

CanSocket::~CanSocket() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace hilsim::can_bridge
