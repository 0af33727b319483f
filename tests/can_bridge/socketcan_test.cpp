#include "hilsim/can_bridge/socketcan.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <linux/can.h>
#include <unistd.h>

namespace hilsim::can_bridge {
namespace {

std::string error_of(const std::string& ifname) {
  try {
    CanSocket::open(ifname);
  } catch (const CanError& e) {
    return e.what();
  }
  return "";
}

bool kernel_has_socketcan() {
  int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(CanSocket, FailureSaysWhatIsMissingAndWhatToDo) {
  std::string msg = error_of("hilsimnone0");
  if (kernel_has_socketcan()) {
    EXPECT_NE(msg.find("no network interface 'hilsimnone0'"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("this kernel has no SocketCAN"), std::string::npos) << msg;
    EXPECT_NE(msg.find("qemu guest harness"), std::string::npos) << msg;
  }
  EXPECT_NE(msg.find("ip link add dev hilsimnone0 type vcan"), std::string::npos) << msg;
}

TEST(CanSocket, RejectsBadInterfaceNames) {
  EXPECT_NE(error_of("").find("is empty or longer"), std::string::npos);
  EXPECT_NE(error_of("a_name_far_too_long_for_linux").find("is empty or longer"), std::string::npos);
}

}  // namespace
}  // namespace hilsim::can_bridge
