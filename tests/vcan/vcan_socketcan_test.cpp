// SocketCanPort on a real virtual CAN interface (vcan0). Run it through
// `scripts/vcan-run -- vcan_socketcan_test` (ctest does): that gives a vcan0
// natively or inside a throw-away VM. Without vcan0 the binary fails with a
// message; it never skips. The interface tests need CAP_NET_ADMIN (root), as
// they delete and re-create vcan0 with `ip link`.
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "sideslip/hal/can_port.hpp"
#include "sideslip/hal/linux/socketcan_port.hpp"

namespace {

using sideslip::hal::CanBusState;
using sideslip::hal::CanFrame;
using sideslip::hal::CanStatus;
using sideslip::hal::TimedCanFrame;
namespace sc = sideslip::hal::socketcan;

constexpr const char* kIface = "vcan0";

std::int64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
std::int64_t mono_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

// Runs an `ip` command; returns its exit status (output shown on failure).
int run_ip(const std::string& args) {
  const std::string cmd = "ip " + args + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return rc == -1 ? -1 : WEXITSTATUS(rc);
}

bool iface_up(const char* name) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", name);
  const bool up = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) != 0;
  ::close(fd);
  return up;
}

// Puts vcan0 back (exists, up, CAN FD MTU) whatever a test did to it.
void restore_vcan0() {
  if (if_nametoindex(kIface) == 0U) run_ip("link add dev vcan0 type vcan");
  if (!iface_up(kIface)) run_ip("link set up dev vcan0");
}

sc::SocketCanConfig config_for(const char* name = kIface) {
  sc::SocketCanConfig cfg{};
  cfg.interface_name = name;
  cfg.reopen_interval_ms = 50;
  return cfg;
}

CanFrame make_frame(std::uint32_t id, std::uint8_t len, std::uint8_t seed, bool extended = false) {
  CanFrame f{};
  f.id = id;
  f.len = len;
  f.extended = extended;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + i * 7);
  return f;
}

// Receives until `want` frames arrived or timeout_ms passed in total.
std::vector<TimedCanFrame> receive_n(sc::SocketCanPort& port, std::size_t want, int timeout_ms) {
  std::vector<TimedCanFrame> got;
  const std::int64_t end = mono_ms() + timeout_ms;
  TimedCanFrame buf[16];
  while (got.size() < want) {
    const std::int64_t left = end - mono_ms();
    if (left <= 0) break;
    const auto r = port.receive(buf, static_cast<std::int32_t>(left));
    for (std::size_t i = 0; i < r.count; ++i) got.push_back(buf[i]);
    if (r.status != CanStatus::kOk && r.status != CanStatus::kTimeout) break;
  }
  return got;
}

void expect_same_frame(const CanFrame& a, const CanFrame& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.len, b.len);
  EXPECT_EQ(a.extended, b.extended);
  EXPECT_EQ(a.remote, b.remote);
  EXPECT_EQ(a.fd, b.fd);
  EXPECT_EQ(a.fd_flags, b.fd_flags);
  if (!a.remote) {
    EXPECT_EQ(std::memcmp(a.data, b.data, a.len), 0) << "id 0x" << std::hex << a.id;
  }
}

class VcanTest : public ::testing::Test {
 protected:
  void SetUp() override { restore_vcan0(); }
  void TearDown() override { restore_vcan0(); }
};

TEST_F(VcanTest, RoundTripBetweenTwoSocketsWithKernelTimestamps) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  EXPECT_EQ(rx.bus_status().state, CanBusState::kErrorActive);

  std::vector<CanFrame> sent;
  for (std::uint8_t i = 0; i < 40; ++i) {
    sent.push_back(make_frame(0x100U + i, static_cast<std::uint8_t>(i % 9), i));
  }
  sent.push_back(make_frame(0x1ABCDEF0U, 8, 0x42, true));
  CanFrame rtr = make_frame(0x7FF, 4, 0);
  rtr.remote = true;
  sent.push_back(rtr);

  const std::int64_t before_us = realtime_us();
  for (const CanFrame& f : sent) ASSERT_EQ(tx.transmit(f), CanStatus::kOk) << tx.last_error();
  const auto got = receive_n(rx, sent.size(), 2000);
  const std::int64_t after_us = realtime_us();

  ASSERT_EQ(got.size(), sent.size());
  std::int64_t prev_us = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    expect_same_frame(got[i].frame, sent[i]);
    // Kernel stamps (CLOCK_REALTIME) fall between our clock reads around the
    // exchange and never go backwards.
    EXPECT_GE(got[i].timestamp_us, before_us) << "frame " << i;
    EXPECT_LE(got[i].timestamp_us, after_us) << "frame " << i;
    EXPECT_GE(got[i].timestamp_us, prev_us) << "frame " << i;
    prev_us = got[i].timestamp_us;
  }
  // The sender does not hear itself unless asked to.
  TimedCanFrame buf[4];
  EXPECT_EQ(tx.receive(buf, 20).status, CanStatus::kTimeout);
}

TEST_F(VcanTest, CanFdFramesRoundTrip) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  ASSERT_TRUE(tx.fd_frames_enabled()) << "kernel without CAN_RAW_FD_FRAMES";
  CanFrame f = make_frame(0x321, 64, 5);
  f.fd = true;
  f.fd_flags = sideslip::hal::kCanFdFlagBrs;
  CanFrame g = make_frame(0x18FF0011U, 12, 9, true);
  g.fd = true;
  // vcan0 is created with the CAN FD MTU (72) by default; an MTU-16 interface
  // answers EINVAL, which the port reports as an invalid argument.
  ASSERT_EQ(tx.transmit(f), CanStatus::kOk) << tx.last_error() << " (vcan0 MTU must be 72)";
  ASSERT_EQ(tx.transmit(g), CanStatus::kOk) << tx.last_error();
  const auto got = receive_n(rx, 2, 2000);
  ASSERT_EQ(got.size(), 2U);
  expect_same_frame(got[0].frame, f);
  expect_same_frame(got[1].frame, g);
}

TEST_F(VcanTest, KernelIdFiltersPassOnlyConfiguredIds) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  sc::SocketCanConfig cfg = config_for();
  ASSERT_EQ(sc::add_filter(cfg, 0x100, 0x7FF, false), CanStatus::kOk);             // exactly 0x100
  ASSERT_EQ(sc::add_filter(cfg, 0x200, 0x7F0, false), CanStatus::kOk);             // 0x200..0x20F
  ASSERT_EQ(sc::add_filter(cfg, 0x18DAF100U, 0x1FFFFF00U, true), CanStatus::kOk);  // ext range
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(cfg), CanStatus::kOk) << rx.last_error();

  struct Case {
    CanFrame frame;
    bool pass;
  } const cases[] = {
      {make_frame(0x100, 1, 1), true},
      {make_frame(0x101, 1, 2), false},
      {make_frame(0x100, 1, 3, true), false},  // same number, but extended
      {make_frame(0x20A, 2, 4), true},
      {make_frame(0x210, 2, 5), false},
      {make_frame(0x18DAF1ABU, 3, 6, true), true},
      {make_frame(0x18DAF2ABU, 3, 7, true), false},
      {make_frame(0x0FF, 0, 8), false},
  };
  std::vector<CanFrame> expected;
  for (const auto& c : cases) {
    ASSERT_EQ(tx.transmit(c.frame), CanStatus::kOk) << tx.last_error();
    if (c.pass) expected.push_back(c.frame);
  }
  const auto got = receive_n(rx, expected.size() + 1, 300);  // wait for one more: none may come
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) expect_same_frame(got[i].frame, expected[i]);
}

TEST_F(VcanTest, ReceiveTimesOutWithoutBlocking) {
  sc::SocketCanPort rx;
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  TimedCanFrame buf[4];
  std::int64_t t0 = mono_ms();
  auto r = rx.receive(buf, 0);
  EXPECT_EQ(r.status, CanStatus::kTimeout);
  EXPECT_EQ(r.count, 0U);
  EXPECT_LT(mono_ms() - t0, 200);  // 0 ms: returns at once (bound generous for a loaded TCG VM)
  t0 = mono_ms();
  r = rx.receive(buf, 120);
  const std::int64_t waited = mono_ms() - t0;
  EXPECT_EQ(r.status, CanStatus::kTimeout);
  EXPECT_GE(waited, 119);
  EXPECT_LT(waited, 5000);  // upper bound only catches a hang; TCG under load is slow
  EXPECT_EQ(rx.receive(buf, 4, -1).status, CanStatus::kInvalidArgument);
}

TEST_F(VcanTest, ReceiveReturnsAtMostCapacityAndKeepsTheRest) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  for (std::uint8_t i = 0; i < 5; ++i)
    ASSERT_EQ(tx.transmit(make_frame(0x10U + i, 1, i)), CanStatus::kOk);
  TimedCanFrame buf[3];
  auto r = rx.receive(buf, 500);
  ASSERT_EQ(r.status, CanStatus::kOk);
  ASSERT_EQ(r.count, 3U);
  EXPECT_EQ(buf[0].frame.id, 0x10U);
  EXPECT_EQ(buf[2].frame.id, 0x12U);
  r = rx.receive(buf, 500);
  ASSERT_EQ(r.count, 2U);
  EXPECT_EQ(buf[0].frame.id, 0x13U);
  EXPECT_EQ(buf[1].frame.id, 0x14U);
}

// vcan has no controller, so the test injects the error frames a CAN driver
// would generate (any CAN_RAW socket may send them on vcan).
TEST_F(VcanTest, ErrorFramesDriveTheBusState) {
  sc::SocketCanPort rx;
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  const int raw = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  ASSERT_GE(raw, 0) << std::strerror(errno);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(kIface));
  ASSERT_EQ(::bind(raw, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0)
      << std::strerror(errno);
  auto send_err = [&](std::uint32_t cls, std::uint8_t crtl, std::uint8_t tec) {
    can_frame f{};
    f.can_id = CAN_ERR_FLAG | cls;
    f.len = CAN_ERR_DLC;
    f.data[1] = crtl;
    f.data[6] = tec;
    ASSERT_EQ(::write(raw, &f, sizeof(f)), static_cast<ssize_t>(sizeof(f))) << std::strerror(errno);
  };
  TimedCanFrame buf[4];
  send_err(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 100);
  EXPECT_EQ(rx.receive(buf, 200).status, CanStatus::kTimeout);  // consumed, not delivered
  EXPECT_EQ(rx.bus_status().state, CanBusState::kErrorWarning);
  EXPECT_EQ(rx.bus_status().tx_error_count, 100);
  send_err(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE, 0);
  rx.receive(buf, 200);
  EXPECT_EQ(rx.bus_status().state, CanBusState::kErrorPassive);
  send_err(CAN_ERR_BUSOFF, 0, 0);
  rx.receive(buf, 200);
  EXPECT_EQ(rx.bus_status().state, CanBusState::kBusOff);
  EXPECT_EQ(rx.bus_status().bus_off_count, 1U);
  send_err(CAN_ERR_RESTARTED, 0, 0);
  rx.receive(buf, 200);
  EXPECT_EQ(rx.bus_status().state, CanBusState::kRestarted);
  EXPECT_EQ(rx.bus_status().restart_count, 1U);
  EXPECT_EQ(rx.bus_status().error_frames, 4U);

  // With deliver_error_frames they also come out of receive(), flagged.
  sc::SocketCanPort rx2;
  sc::SocketCanConfig cfg = config_for();
  cfg.deliver_error_frames = true;
  ASSERT_EQ(rx2.open(cfg), CanStatus::kOk) << rx2.last_error();
  send_err(CAN_ERR_ACK, 0, 0);
  const auto r = rx2.receive(buf, 500);
  ASSERT_EQ(r.count, 1U);
  EXPECT_TRUE(buf[0].frame.error);
  EXPECT_EQ(buf[0].frame.id, CAN_ERR_ACK);
  ::close(raw);
}

TEST_F(VcanTest, OwnTransmitIsConfirmedWithAKernelTimestamp) {
  sc::SocketCanPort port;
  sc::SocketCanConfig cfg = config_for();
  cfg.confirm_own_tx = true;
  ASSERT_EQ(port.open(cfg), CanStatus::kOk) << port.last_error();
  const std::int64_t before_us = realtime_us();
  ASSERT_EQ(port.transmit(make_frame(0x55, 2, 1)), CanStatus::kOk);
  TimedCanFrame buf[2];
  EXPECT_EQ(port.receive(buf, 200).status, CanStatus::kTimeout);  // echo is not a received frame
  EXPECT_EQ(port.bus_status().tx_confirmed, 1U);
  EXPECT_GE(port.bus_status().last_tx_confirm_us, before_us);
  EXPECT_LE(port.bus_status().last_tx_confirm_us, realtime_us());
}

TEST_F(VcanTest, ReceiveBufferOverflowIsCounted) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  sc::SocketCanConfig cfg = config_for();
  cfg.receive_buffer_bytes = 1;  // the kernel rounds up to its minimum (a few frames)
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(cfg), CanStatus::kOk) << rx.last_error();
  constexpr int kSent = 500;
  for (int i = 0; i < kSent; ++i) ASSERT_EQ(tx.transmit(make_frame(0x1, 8, 0)), CanStatus::kOk);
  std::size_t got = 0;
  TimedCanFrame buf[16];
  for (;;) {
    const auto r = rx.receive(buf, 100);
    if (r.count == 0) break;
    got += r.count;
  }
  EXPECT_GT(got, 0U);
  EXPECT_LT(got, static_cast<std::size_t>(kSent));
  // The kernel reports drops with the next frame queued after them.
  ASSERT_EQ(tx.transmit(make_frame(0x2, 1, 0)), CanStatus::kOk);
  const auto last = rx.receive(buf, 500);
  ASSERT_EQ(last.count, 1U);
  EXPECT_EQ(buf[0].frame.id, 0x2U);
  EXPECT_EQ(got + rx.bus_status().rx_dropped, static_cast<std::size_t>(kSent));
}

// A token-bucket qdisc on vcan0 (1 B/s, 16 frames of queue) makes the kernel
// answer ENOBUFS like a busy controller would. The rate is so low that the queue
// never drains by itself during a test (one 16-byte frame per 16 s): a full
// queue stays full until the test removes the qdisc.
class VcanTxQueueTest : public VcanTest {
 protected:
  void SetUp() override {
    VcanTest::SetUp();
    const int rc = std::system("tc qdisc replace dev vcan0 root tbf rate 8bit burst 64 limit 256");
    ASSERT_EQ(rc, 0) << "tc qdisc ... tbf failed (needs CAP_NET_ADMIN and sch_tbf)";
  }
  void TearDown() override {
    (void)std::system("tc qdisc del dev vcan0 root 2>/dev/null");
    VcanTest::TearDown();
  }
};

TEST_F(VcanTxQueueTest, FullQueueIsWouldBlockAfterBoundedRetryThenRecovers) {
  sc::SocketCanConfig no_retry = config_for();
  no_retry.tx_retry_count = 0;
  sc::SocketCanPort filler;
  ASSERT_EQ(filler.open(no_retry), CanStatus::kOk) << filler.last_error();
  int sent = 0;
  CanStatus s = CanStatus::kOk;
  for (int i = 0; i < 200 && s == CanStatus::kOk; ++i) {
    s = filler.transmit(make_frame(0x10, 8, 0));
    if (s == CanStatus::kOk) ++sent;
  }
  ASSERT_EQ(s, CanStatus::kWouldBlock) << filler.last_error();
  EXPECT_GT(sent, 0);
  EXPECT_LT(sent, 200);
  EXPECT_EQ(filler.bus_status().tx_would_block, 1U);
  EXPECT_NE(std::string(filler.last_error()).find("full"), std::string::npos)
      << filler.last_error();
  EXPECT_EQ(filler.bus_status().state, CanBusState::kErrorActive);  // not an interface error

  // The queue is still full, so the retrier's first attempt is refused for sure;
  // a thread frees the queue (removes the qdisc) while the retrier waits between
  // attempts, and a retry goes out. (With a draining bucket the slot could free
  // before the first attempt: it did under ASan in the VM, 0 retries.)
  sc::SocketCanConfig patient = config_for();
  patient.tx_retry_count = 100;  // 100 x 20 ms: time enough for tc in a TCG VM
  patient.tx_retry_wait_us = 20000;
  sc::SocketCanPort retrier;
  ASSERT_EQ(retrier.open(patient), CanStatus::kOk) << retrier.last_error();
  ASSERT_EQ(filler.transmit(make_frame(0x10, 8, 0)), CanStatus::kWouldBlock)
      << "the queue drained by itself; the test cannot show a retry";
  std::thread release([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    (void)std::system("tc qdisc del dev vcan0 root");
  });
  const CanStatus retried = retrier.transmit(make_frame(0x11, 8, 0));
  release.join();
  ASSERT_EQ(retried, CanStatus::kOk) << retrier.last_error();
  EXPECT_GE(retrier.bus_status().tx_retries, 1U);
  EXPECT_LE(retrier.bus_status().tx_retries, 100U);
  EXPECT_EQ(retrier.bus_status().tx_would_block, 0U);
}

TEST_F(VcanTest, InvalidFramesAreRejectedBeforeTheKernel) {
  sc::SocketCanPort tx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  CanFrame f = make_frame(0x800, 1, 0);  // 12-bit standard ID
  EXPECT_EQ(tx.transmit(f), CanStatus::kInvalidArgument);
  EXPECT_NE(std::string(tx.last_error()).find("0x800"), std::string::npos) << tx.last_error();
  f = make_frame(0x100, 8, 0);
  f.len = 9;
  EXPECT_EQ(tx.transmit(f), CanStatus::kInvalidArgument);
}

TEST_F(VcanTest, InterfaceDeletedAndRecreatedIsReportedLostThenResumes) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  ASSERT_EQ(tx.transmit(make_frame(0x1, 1, 1)), CanStatus::kOk);
  ASSERT_EQ(receive_n(rx, 1, 1000).size(), 1U);

  ASSERT_EQ(run_ip("link del dev vcan0"), 0) << "ip link del vcan0 failed (needs CAP_NET_ADMIN)";
  TimedCanFrame buf[4];
  auto r = rx.receive(buf, 200);
  EXPECT_EQ(r.status, CanStatus::kInterfaceLost);
  EXPECT_EQ(rx.bus_status().state, CanBusState::kInterfaceLost);
  EXPECT_EQ(rx.bus_status().interface_lost_count, 1U);
  EXPECT_NE(std::string(rx.last_error()).find("vcan0"), std::string::npos) << rx.last_error();
  EXPECT_EQ(tx.transmit(make_frame(0x2, 1, 2)), CanStatus::kInterfaceLost) << tx.last_error();
  EXPECT_EQ(tx.bus_status().state, CanBusState::kInterfaceLost);
  // While it is gone, receive keeps honouring its timeout.
  const std::int64_t t0 = mono_ms();
  EXPECT_EQ(rx.receive(buf, 150).status, CanStatus::kInterfaceLost);
  EXPECT_GE(mono_ms() - t0, 149);

  ASSERT_EQ(run_ip("link add dev vcan0 type vcan"), 0);
  ASSERT_EQ(run_ip("link set up dev vcan0"), 0);
  // Both ports re-open by name (rate-limited at 50 ms here) and traffic resumes.
  bool resumed = false;
  const std::int64_t end = mono_ms() + 10000;  // generous: ip in a loaded TCG VM
  while (!resumed && mono_ms() < end) {
    const CanStatus ts = tx.transmit(make_frame(0x3, 1, 3));
    r = rx.receive(buf, 50);
    resumed = ts == CanStatus::kOk && r.status == CanStatus::kOk && r.count >= 1 &&
              buf[0].frame.id == 0x3U;
  }
  ASSERT_TRUE(resumed) << "rx: " << rx.last_error() << " tx: " << tx.last_error();
  EXPECT_EQ(rx.bus_status().state, CanBusState::kErrorActive);
  EXPECT_EQ(rx.bus_status().reopen_count, 1U);
  EXPECT_EQ(tx.bus_status().reopen_count, 1U);
}

TEST_F(VcanTest, InterfaceDownAndUpIsReportedLostThenResumes) {
  sc::SocketCanPort tx;
  sc::SocketCanPort rx;
  ASSERT_EQ(tx.open(config_for()), CanStatus::kOk) << tx.last_error();
  ASSERT_EQ(rx.open(config_for()), CanStatus::kOk) << rx.last_error();
  ASSERT_EQ(run_ip("link set down dev vcan0"), 0);
  TimedCanFrame buf[4];
  EXPECT_EQ(rx.receive(buf, 200).status, CanStatus::kInterfaceLost);
  EXPECT_NE(std::string(rx.last_error()).find("vcan0"), std::string::npos);
  // A port opened while the interface is down is configured but lost.
  sc::SocketCanPort late;
  EXPECT_EQ(late.open(config_for()), CanStatus::kInterfaceLost);
  EXPECT_NE(std::string(late.last_error()).find("'vcan0' is down"), std::string::npos)
      << late.last_error();
  ASSERT_EQ(run_ip("link set up dev vcan0"), 0);
  bool resumed = false;
  const std::int64_t end = mono_ms() + 10000;  // generous: ip in a loaded TCG VM
  while (!resumed && mono_ms() < end) {
    (void)tx.transmit(make_frame(0x4, 1, 4));
    const auto r = rx.receive(buf, 50);
    const auto r2 = late.receive(buf, 1);
    resumed = r.status == CanStatus::kOk && r2.status != CanStatus::kInterfaceLost &&
              late.bus_status().state == CanBusState::kErrorActive;
  }
  EXPECT_TRUE(resumed) << rx.last_error() << " / " << late.last_error();
}

TEST_F(VcanTest, MissingOrWrongInterfaceIsAClearError) {
  sc::SocketCanPort port;
  EXPECT_EQ(port.open(config_for("nosuchcan0")), CanStatus::kNoSuchInterface);
  const std::string msg = port.last_error();
  EXPECT_NE(msg.find("'nosuchcan0' not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find(std::strerror(ENODEV)), std::string::npos) << msg;
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.open(config_for("lo")), CanStatus::kInvalidArgument);
  EXPECT_NE(std::string(port.last_error()).find("'lo' is not a CAN interface"), std::string::npos)
      << port.last_error();
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  // Fail loudly (never skip) when there is nothing to test on.
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (probe < 0) {
    std::fprintf(stderr,
                 "vcan_socketcan_test: FAILED: socket(PF_CAN): %s. This kernel has no CAN; run "
                 "through scripts/vcan-run -- %s\n",
                 std::strerror(errno), argv[0]);
    return 1;
  }
  ::close(probe);
  if (if_nametoindex(kIface) == 0U) {
    std::fprintf(stderr,
                 "vcan_socketcan_test: FAILED: no interface vcan0 (%s). Run through "
                 "scripts/vcan-run -- %s, or: modprobe vcan; ip link add dev vcan0 type vcan; "
                 "ip link set up vcan0\n",
                 std::strerror(errno), argv[0]);
    return 1;
  }
  return RUN_ALL_TESTS();
}
