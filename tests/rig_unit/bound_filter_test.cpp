// The bound filter (bound_filter.hpp) against the kernel: attached to a loopback UDP socket found
// by its port, it drops exactly the LCM datagrams that claim more than their channel's bound
// (LC03 by the declared msg_size, LC02 by the payload's length) and passes everything else.
// Which datagrams arrive is read after a marker datagram that always passes (loopback keeps a
// socket pair's order), so nothing waits for a moment to pass.
#include "ffrig/rig/bound_filter.hpp"

#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace ffrig::rig {
namespace {

using Bytes = std::vector<std::uint8_t>;

void be32(Bytes& b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void name(Bytes& b, const std::string& channel) {
  b.insert(b.end(), channel.begin(), channel.end());
  b.push_back(0);
}

// LC02: magic, seqno (the datagram's id here), channel NUL, `payload` bytes.
Bytes lc02(std::uint32_t id, const std::string& channel, std::size_t payload) {
  Bytes b;
  be32(b, 0x4c433032);
  be32(b, id);
  name(b, channel);
  b.resize(b.size() + payload, 0xa5);
  return b;
}

// LC03 fragment `no` of 2 of a message of `total` bytes; fragment 0 carries the channel.
Bytes lc03(std::uint32_t id, const std::string& channel, std::uint32_t total, std::uint16_t no) {
  Bytes b;
  be32(b, 0x4c433033);
  be32(b, id);
  be32(b, total);
  be32(b, no == 0 ? 0 : total - 64);
  b.push_back(static_cast<std::uint8_t>(no >> 8));
  b.push_back(static_cast<std::uint8_t>(no));
  b.push_back(0);
  b.push_back(2);
  if (no == 0) name(b, channel);
  b.resize(b.size() + 64, 0x5a);
  return b;
}

class BoundFilterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rx_ = socket(AF_INET, SOCK_DGRAM, 0);
    tx_ = socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(rx_, 0);
    ASSERT_GE(tx_, 0);
    to_.sin_family = AF_INET;
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(bind(rx_, reinterpret_cast<sockaddr*>(&to_), sizeof to_), 0);
    socklen_t len = sizeof to_;
    ASSERT_EQ(getsockname(rx_, reinterpret_cast<sockaddr*>(&to_), &len), 0);
    int big = 4 << 20;
    setsockopt(rx_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  }
  void TearDown() override {
    close(rx_);
    close(tx_);
  }
  void send(const Bytes& d) {
    ASSERT_EQ(sendto(tx_, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to_), sizeof to_),
              static_cast<ssize_t>(d.size()));
  }
  // The ids of the datagrams that arrived before the marker (id 0, an LC02 of another channel).
  std::set<std::uint32_t> arrived() {
    send(lc02(0, "MARKER", 8));
    std::set<std::uint32_t> ids;
    std::vector<std::uint8_t> buf(70000);
    for (;;) {
      pollfd p{rx_, POLLIN, 0};
      if (poll(&p, 1, 5000) != 1) {
        ADD_FAILURE() << "the marker did not arrive";
        return ids;
      }
      const ssize_t n = recv(rx_, buf.data(), buf.size(), 0);
      if (n < 8) continue;
      const std::uint32_t id = (std::uint32_t{buf[4]} << 24) | (std::uint32_t{buf[5]} << 16) |
                               (std::uint32_t{buf[6]} << 8) | buf[7];
      if (id == 0) return ids;
      ids.insert(id);
    }
  }
  int port() const { return ntohs(to_.sin_port); }

  int rx_ = -1, tx_ = -1;
  sockaddr_in to_{};
  const std::vector<DatagramBound> channels_{{"FFRIG_THETA", 1000}, {"FFRIG_PLANT_U", 200}};
};

TEST_F(BoundFilterTest, FindsTheSocketByItsPort) {
  EXPECT_EQ(udp_sockets_on_port(port()), std::vector<int>{rx_});
}

TEST_F(BoundFilterTest, PassesEverythingWithoutAFilter) {
  send(lc03(1, "FFRIG_THETA", (1u << 28) - 64, 0));
  send(lc02(2, "FFRIG_PLANT_U", 5000));
  EXPECT_EQ(arrived(), (std::set<std::uint32_t>{1, 2}));
}

TEST_F(BoundFilterTest, DropsWhatClaimsMoreThanItsChannelsBound) {
  for (int fd : udp_sockets_on_port(port()))
    ASSERT_EQ(attach_bound_filter(fd, bound_filter_program(channels_)), "");
  // LC02: the payload after the channel's NUL against the channel's bound.
  send(lc02(10, "FFRIG_THETA", 1000));
  send(lc02(11, "FFRIG_THETA", 1001));
  send(lc02(12, "FFRIG_PLANT_U", 200));
  send(lc02(13, "FFRIG_PLANT_U", 201));
  send(lc02(14, "FFRIG_THETA_DECISION", 5000));  // a longer name with the same start: not THETA
  send(lc02(15, "FFRIG_THET", 5000));
  // LC03 fragment 0: the declared total against the channel's bound.
  send(lc03(20, "FFRIG_THETA", 1000, 0));
  send(lc03(21, "FFRIG_THETA", 1001, 0));
  send(lc03(22, "FFRIG_THETA", (1u << 28) - 64, 0));  // the forgery
  send(lc03(23, "FFRIG_PLANT_U", 200, 0));
  send(lc03(24, "FFRIG_PLANT_U", 1000, 0));
  // Fragment 0 of another channel, and later fragments: the port's largest bound.
  send(lc03(30, "OTHER", 1000, 0));
  send(lc03(31, "OTHER", 1001, 0));
  send(lc03(32, "", 1000, 1));
  send(lc03(33, "", (1u << 28) - 64, 1));
  // Not LCM, or too short for the header it claims.
  Bytes junk = {'x', 'y', 'z', 0, 0, 0, 0, 40, 1, 2, 3};
  send(junk);
  Bytes cut = lc03(41, "FFRIG_THETA", 1000, 0);
  cut.resize(14);  // magic, id, msg_size, half an offset: LCM would read past its end
  send(cut);
  EXPECT_EQ(arrived(), (std::set<std::uint32_t>{10, 12, 14, 15, 20, 23, 30, 32, 40}));
}

TEST_F(BoundFilterTest, RefusesNamesLcmCannotCarry) {
  EXPECT_THROW(bound_filter_program({{"", 10}}), std::invalid_argument);
  EXPECT_THROW(bound_filter_program({{std::string(64, 'A'), 10}}), std::invalid_argument);
  EXPECT_NO_THROW(bound_filter_program({{std::string(63, 'A'), 10}}));
}

TEST_F(BoundFilterTest, ReportsAFailedAttach) {
  EXPECT_NE(attach_bound_filter(-1, bound_filter_program(channels_)), "");
}

}  // namespace
}  // namespace ffrig::rig
