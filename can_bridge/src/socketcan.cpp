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
#include <vector>

namespace hilsim::can_bridge {

namespace {

// How to bring the interface up: a virtual bus takes no bit rate, a real one needs it.
std::string vcan_help(const std::string& ifname) {
  if (ifname.rfind("vcan", 0) == 0)
    return "on a Linux host: 'modprobe vcan && ip link add dev " + ifname + " type vcan && ip link set up " + ifname +
           "'";
  return "on a Linux host: 'ip link set " + ifname + " up type can bitrate 500000' (the bus's bit rate), or a "
         "virtual bus: 'modprobe vcan && ip link add dev " + ifname + " type vcan && ip link set up " + ifname + "'";
}

// setsockopt that must succeed: the socket is unusable for the bridge otherwise.
void set_option(int fd, int level, int name, const void* value, socklen_t size, const char* what) {
  if (::setsockopt(fd, level, name, value, size) != 0) {
    int err = errno;
    ::close(fd);
    throw CanError(std::string("setsockopt(") + what + "): " + std::strerror(err));
  }
}

}  // namespace

CanSocket CanSocket::open(const std::string& ifname, std::optional<std::span<const std::uint32_t>> only_ids) {
  if (ifname.empty() || ifname.size() >= IFNAMSIZ)
    throw CanError("CAN interface name '" + ifname + "' is empty or longer than " +
                   std::to_string(IFNAMSIZ - 1) + " characters");
  int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    int err = errno;
    if (err == EAFNOSUPPORT)
      throw CanError("this kernel has no SocketCAN (socket(PF_CAN, SOCK_RAW, CAN_RAW): " +
                     std::string(std::strerror(err)) +
                     "). Run it inside the guest harness, tools/vcan_guest.sh -- COMMAND "
                     "(docs/guest-harness.md), or " + vcan_help(ifname));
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
  if (only_ids) {
    std::vector<can_filter> filters;
    for (std::uint32_t id : *only_ids)
      filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});  // exactly this standard data frame
    set_option(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
               static_cast<socklen_t>(filters.size() * sizeof(can_filter)), "CAN_RAW_FILTER");
  }
  const can_err_mask_t all_errors = CAN_ERR_MASK;
  set_option(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all_errors, sizeof all_errors, "CAN_RAW_ERR_FILTER");
  const int on = 1;
  set_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
  set_option(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
  return CanSocket(fd, ifname);
}

SendResult CanSocket::send(const can_frame& frame) noexcept {
  if (::send(fd_, &frame, sizeof frame, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof frame)) return SendResult::sent;
  last_error_ = errno;
  return last_error_ == ENOBUFS || last_error_ == EAGAIN ? SendResult::queue_full : SendResult::failed;
}

bool CanSocket::receive(ReceivedFrame& out) noexcept {
  // Room for both control messages, as candump sizes it.
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  iovec iov{&out.frame, sizeof out.frame};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    last_error_ = errno == EAGAIN || errno == EWOULDBLOCK ? 0 : errno;
    return false;
  }
  if (n != static_cast<ssize_t>(sizeof(can_frame))) {  // a CAN FD frame cannot arrive (not enabled)
    last_error_ = EPROTO;
    return false;
  }
  out.kernel_time_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts;
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      out.kernel_time_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::memcpy(&out.kernel_drops, CMSG_DATA(c), sizeof out.kernel_drops);
    }
  }
  return true;
}

CanSocket::CanSocket(CanSocket&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), last_error_(o.last_error_), name_(std::move(o.name_)) {}

CanSocket& CanSocket::operator=(CanSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    last_error_ = o.last_error_;
    name_ = std::move(o.name_);
  }
  return *this;
}

CanSocket::~CanSocket() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace hilsim::can_bridge
