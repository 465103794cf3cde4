// SocketCAN backend pieces that need no CAN interface: frame conversion,
// error-frame -> bus-state mapping, frame validation, configuration and
// open() errors. Reference values come from linux/can.h and
// linux/can/error.h as literal numbers, not from the code under test.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "sideslip/hal/can_port.hpp"
#include "sideslip/hal/linux/socketcan_port.hpp"

namespace {

using sideslip::hal::CanBusState;
using sideslip::hal::CanBusStatus;
using sideslip::hal::CanFrame;
using sideslip::hal::CanStatus;
namespace sc = sideslip::hal::socketcan;

TEST(SocketCanConvert, ClassicStandardFrameFromLinux) {
  canfd_frame raw{};
  raw.can_id = 0x123U;
  raw.len = 3;
  raw.data[0] = 0xDE;
  raw.data[1] = 0xAD;
  raw.data[2] = 0x01;
  CanFrame f{};
  ASSERT_EQ(sc::from_linux(raw, 16, f), CanStatus::kOk);  // CAN_MTU = 16
  EXPECT_EQ(f.id, 0x123U);
  EXPECT_EQ(f.len, 3);
  EXPECT_FALSE(f.extended);
  EXPECT_FALSE(f.fd);
  EXPECT_FALSE(f.remote);
  EXPECT_FALSE(f.error);
  EXPECT_EQ(f.data[0], 0xDE);
  EXPECT_EQ(f.data[1], 0xAD);
  EXPECT_EQ(f.data[2], 0x01);
  EXPECT_EQ(f.data[3], 0x00);
}

TEST(SocketCanConvert, ExtendedRemoteAndErrorFlagsFromLinux) {
  canfd_frame raw{};
  raw.can_id = 0x80000000U | 0x40000000U | 0x18DAF110U;  // EFF | RTR | id
  raw.len = 8;
  raw.data[0] = 0x55;  // must not be copied for a remote frame
  CanFrame f{};
  ASSERT_EQ(sc::from_linux(raw, 16, f), CanStatus::kOk);
  EXPECT_EQ(f.id, 0x18DAF110U);
  EXPECT_TRUE(f.extended);
  EXPECT_TRUE(f.remote);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[0], 0);

  canfd_frame err{};
  err.can_id = 0x20000000U | 0x004U | 0x040U;  // ERR_FLAG | CRTL | BUSOFF
  err.len = 8;
  ASSERT_EQ(sc::from_linux(err, 16, f), CanStatus::kOk);
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, 0x044U);
}

TEST(SocketCanConvert, FdFrameRoundTripKeepsFlagsAndPayload) {
  CanFrame f{};
  f.id = 0x7FF;
  f.fd = true;
  f.fd_flags = sideslip::hal::kCanFdFlagBrs;
  f.len = 64;
  for (int i = 0; i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(i * 3);
  canfd_frame raw{};
  std::size_t nbytes = 0;
  ASSERT_EQ(sc::to_linux(f, raw, nbytes), CanStatus::kOk);
  EXPECT_EQ(nbytes, 72U);  // CANFD_MTU
  EXPECT_EQ(raw.can_id, 0x7FFU);
  EXPECT_EQ(raw.flags, 0x01);  // CANFD_BRS
  EXPECT_EQ(raw.len, 64);
  EXPECT_EQ(raw.data[63], 189);
  CanFrame back{};
  ASSERT_EQ(sc::from_linux(raw, nbytes, back), CanStatus::kOk);
  EXPECT_TRUE(back.fd);
  EXPECT_EQ(back.fd_flags, sideslip::hal::kCanFdFlagBrs);
  EXPECT_EQ(std::memcmp(back.data, f.data, 64), 0);
}

TEST(SocketCanConvert, ExtendedToLinuxSetsEffFlag) {
  CanFrame f{};
  f.id = 0x1ABCDE;
  f.extended = true;
  f.len = 1;
  f.data[0] = 9;
  canfd_frame raw{};
  std::size_t nbytes = 0;
  ASSERT_EQ(sc::to_linux(f, raw, nbytes), CanStatus::kOk);
  EXPECT_EQ(nbytes, 16U);
  EXPECT_EQ(raw.can_id, 0x801ABCDEU);
}

TEST(SocketCanConvert, RejectsBadSizesAndFrames) {
  canfd_frame raw{};
  CanFrame f{};
  EXPECT_EQ(sc::from_linux(raw, 15, f), CanStatus::kInvalidArgument);
  raw.len = 9;
  EXPECT_EQ(sc::from_linux(raw, 16, f), CanStatus::kInvalidArgument);

  std::size_t nbytes = 0;
  CanFrame bad{};
  bad.len = 9;  // classic max is 8
  EXPECT_EQ(sc::to_linux(bad, raw, nbytes), CanStatus::kInvalidArgument);
  bad = CanFrame{};
  bad.id = 0x800;  // 12 bits in a standard ID
  EXPECT_EQ(sc::to_linux(bad, raw, nbytes), CanStatus::kInvalidArgument);
  bad = CanFrame{};
  bad.fd = true;
  bad.len = 13;  // not a CAN FD length
  EXPECT_EQ(sc::to_linux(bad, raw, nbytes), CanStatus::kInvalidArgument);
  bad.len = 12;
  EXPECT_EQ(sc::to_linux(bad, raw, nbytes), CanStatus::kOk);
  bad.remote = true;  // FD has no RTR
  EXPECT_EQ(sc::to_linux(bad, raw, nbytes), CanStatus::kInvalidArgument);
}

CanFrame error_frame(std::uint32_t cls, std::uint8_t crtl = 0, std::uint8_t tec = 0,
                     std::uint8_t rec = 0) {
  CanFrame f{};
  f.error = true;
  f.id = cls;
  f.len = 8;
  f.data[1] = crtl;
  f.data[6] = tec;
  f.data[7] = rec;
  return f;
}

TEST(SocketCanErrorFrames, ControllerStatesMapToIsoStates) {
  // Class bits: CRTL 0x004, BUSOFF 0x040, RESTARTED 0x100, CNT 0x200.
  // data[1]: RX_WARNING 0x04, TX_WARNING 0x08, RX_PASSIVE 0x10, TX_PASSIVE 0x20, ACTIVE 0x40.
  CanBusStatus s{};
  s.state = CanBusState::kErrorActive;
  sc::apply_error_frame(error_frame(0x004U | 0x200U, 0x08, 97, 3), s);
  EXPECT_EQ(s.state, CanBusState::kErrorWarning);
  EXPECT_EQ(s.tx_error_count, 97);
  EXPECT_EQ(s.rx_error_count, 3);
  sc::apply_error_frame(error_frame(0x004U, 0x10), s);
  EXPECT_EQ(s.state, CanBusState::kErrorPassive);
  sc::apply_error_frame(error_frame(0x040U), s);
  EXPECT_EQ(s.state, CanBusState::kBusOff);
  EXPECT_EQ(s.bus_off_count, 1U);
  sc::apply_error_frame(error_frame(0x040U), s);  // still bus-off: not a new transition
  EXPECT_EQ(s.bus_off_count, 1U);
  sc::apply_error_frame(error_frame(0x100U), s);
  EXPECT_EQ(s.state, CanBusState::kRestarted);
  EXPECT_EQ(s.restart_count, 1U);
  sc::apply_error_frame(error_frame(0x004U, 0x40), s);
  EXPECT_EQ(s.state, CanBusState::kErrorActive);
  EXPECT_EQ(s.error_frames, 6U);
  // TX passive and warning bits together: passive is the worse state.
  sc::apply_error_frame(error_frame(0x004U, 0x20 | 0x04), s);
  EXPECT_EQ(s.state, CanBusState::kErrorPassive);
  // A protocol-violation-only frame (0x008) counts but keeps the state.
  sc::apply_error_frame(error_frame(0x008U), s);
  EXPECT_EQ(s.state, CanBusState::kErrorPassive);
  EXPECT_EQ(s.error_frames, 8U);
  // Bus-off reported together with a controller state: bus-off wins.
  sc::apply_error_frame(error_frame(0x004U | 0x040U, 0x08), s);
  EXPECT_EQ(s.state, CanBusState::kBusOff);
  EXPECT_EQ(s.bus_off_count, 2U);
}

TEST(SocketCanConfig, FilterCapacityAndIdRangeAreChecked) {
  sc::SocketCanConfig cfg{};
  for (std::size_t i = 0; i < sc::kMaxFilters; ++i) {
    ASSERT_EQ(sc::add_filter(cfg, static_cast<std::uint32_t>(i), 0x7FF, false), CanStatus::kOk);
  }
  EXPECT_EQ(sc::add_filter(cfg, 1, 0x7FF, false), CanStatus::kCapacityExceeded);
  sc::SocketCanConfig cfg2{};
  EXPECT_EQ(sc::add_filter(cfg2, 0x800, 0x7FF, false), CanStatus::kInvalidArgument);
  EXPECT_EQ(sc::add_filter(cfg2, 0x800, 0x1FFFFFFF, true), CanStatus::kOk);
}

TEST(SocketCanOpen, BadConfigurationIsAClearError) {
  sc::SocketCanPort port;
  sc::SocketCanConfig cfg{};
  cfg.interface_name = "";
  EXPECT_EQ(port.open(cfg), CanStatus::kInvalidArgument);
  EXPECT_NE(std::string(port.last_error()).find("empty interface name"), std::string::npos);
  cfg.interface_name = "a_name_longer_than_15";
  EXPECT_EQ(port.open(cfg), CanStatus::kInvalidArgument);
  EXPECT_NE(std::string(port.last_error()).find("a_name_longer_than_15"), std::string::npos);
  EXPECT_FALSE(port.is_open());
  sideslip::hal::TimedCanFrame frames[4];
  EXPECT_EQ(port.receive(frames, 0).status, CanStatus::kNotOpen);
  EXPECT_EQ(port.transmit(CanFrame{}), CanStatus::kNotOpen);
  EXPECT_EQ(port.bus_status().state, CanBusState::kClosed);
}

// On a kernel without AF_CAN the error says so (with errno text); on one with
// it, a missing interface is named. Which one applies is decided by an
// independent socket() probe.
TEST(SocketCanOpen, MissingInterfaceOrMissingKernelSupportIsNamed) {
  const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  const int probe_errno = errno;
  if (probe >= 0) ::close(probe);
  sc::SocketCanPort port;
  sc::SocketCanConfig cfg{};
  cfg.interface_name = "nosuchcan7";
  const CanStatus s = port.open(cfg);
  const std::string msg = port.last_error();
  if (probe < 0) {
    ASSERT_EQ(probe_errno, EAFNOSUPPORT);
    EXPECT_EQ(s, CanStatus::kNotSupported) << msg;
    EXPECT_NE(msg.find("no CAN support"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::strerror(EAFNOSUPPORT)), std::string::npos) << msg;
  } else {
    EXPECT_EQ(s, CanStatus::kNoSuchInterface) << msg;
    EXPECT_NE(msg.find("'nosuchcan7' not found"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::strerror(ENODEV)), std::string::npos) << msg;
  }
  EXPECT_FALSE(port.is_open());
}

TEST(CanPortStrings, EveryStatusHasAName) {
  EXPECT_STREQ(sideslip::hal::to_string(CanStatus::kWouldBlock), "would block (tx queue full)");
  EXPECT_STREQ(sideslip::hal::to_string(CanBusState::kBusOff), "bus-off");
  static_assert(sideslip::hal::is_can_port_v<sc::SocketCanPort>);
  static_assert(!sideslip::hal::is_can_port_v<int>);
}

}  // namespace
