#include "hilsim/can_bridge/socketcan.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "vcan.hpp"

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

TEST(CanSocket, FailureSaysWhatIsMissingAndWhatToDo) {
  std::string msg = error_of("hilsimnone0");
  if (testing::kernel_has_socketcan()) {
    EXPECT_NE(msg.find("no network interface 'hilsimnone0'"), std::string::npos) << msg;
  } else {
    EXPECT_NE(msg.find("this kernel has no SocketCAN"), std::string::npos) << msg;
    EXPECT_NE(msg.find("inside the guest harness, tools/vcan_guest.sh"), std::string::npos) << msg;
  }
  EXPECT_NE(msg.find("ip link add dev hilsimnone0 type vcan"), std::string::npos) << msg;
}

TEST(CanSocket, RejectsBadInterfaceNames) {
  EXPECT_NE(error_of("").find("is empty or longer"), std::string::npos);
  EXPECT_NE(error_of("a_name_far_too_long_for_linux").find("is empty or longer"), std::string::npos);
}

// On a real interface (vcan0 inside the guest harness, tests/guest/): two
// sockets, a frame from one reaches the other, and an empty socket does not
// block. On a host without SocketCAN there is nothing to test here.
TEST(CanSocket, OnARealInterfaceAFrameGoesFromOneSocketToAnother) {
  if (!testing::kernel_has_socketcan()) GTEST_SKIP() << "no SocketCAN in this kernel: tests/guest runs this in the guest harness";
  const std::string ifname = testing::test_can_interface();
  CanSocket tx = CanSocket::open(ifname), rx = CanSocket::open(ifname);
  can_frame none{};
  EXPECT_EQ(::read(rx.fd(), &none, sizeof none), -1);
  EXPECT_EQ(errno, EAGAIN);  // non-blocking: nothing there, no wait
  can_frame out{};
  out.can_id = 0x123;
  out.len = 3;
  out.data[0] = 0xde, out.data[1] = 0xad, out.data[2] = 0x01;
  ASSERT_EQ(::write(tx.fd(), &out, sizeof out), static_cast<ssize_t>(sizeof out)) << std::strerror(errno);
  pollfd p{rx.fd(), POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 1000), 1);
  can_frame in{};
  ASSERT_EQ(::read(rx.fd(), &in, sizeof in), static_cast<ssize_t>(sizeof in));
  EXPECT_EQ(in.can_id, 0x123u);
  EXPECT_EQ(in.len, 3);
  EXPECT_EQ(std::memcmp(in.data, out.data, 3), 0);
}

}  // namespace
}  // namespace hilsim::can_bridge
