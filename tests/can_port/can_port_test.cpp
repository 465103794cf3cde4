// CanPort contract on the in-memory backend, and frame validation against the
// ISO 11898-1 / CAN FD length table.
#include <gtest/gtest.h>

#include "sideslip/hal/can_port.hpp"
#include "sideslip/hal/memory_can_port.hpp"

namespace {

using sideslip::hal::CanBusState;
using sideslip::hal::CanFrame;
using sideslip::hal::CanPort;
using sideslip::hal::CanStatus;
using sideslip::hal::MemoryCanPort;
using sideslip::hal::TimedCanFrame;

// Firmware-style generic code: statically dispatched through the CRTP base.
template <class Port>
std::size_t forward_all(CanPort<Port>& port) {
  TimedCanFrame frames[2];
  std::size_t forwarded = 0;
  for (;;) {
    const auto r = port.receive(frames, 0);
    for (std::size_t i = 0; i < r.count; ++i) {
      CanFrame f = frames[i].frame;
      f.id += 1;
      if (port.transmit(f) == CanStatus::kOk) ++forwarded;
    }
    if (r.status != CanStatus::kOk) return forwarded;
  }
}

TimedCanFrame timed(std::uint32_t id, std::int64_t t_us) {
  TimedCanFrame t{};
  t.timestamp_us = t_us;
  t.frame.id = id;
  t.frame.len = 1;
  t.frame.data[0] = static_cast<std::uint8_t>(id);
  return t;
}

TEST(MemoryCanPort, ReceiveKeepsOrderAndCapacityThenTimesOut) {
  MemoryCanPort<3, 8> port;
  EXPECT_EQ(port.inject(timed(0x10, 100)), CanStatus::kOk);
  EXPECT_EQ(port.inject(timed(0x11, 200)), CanStatus::kOk);
  EXPECT_EQ(port.inject(timed(0x12, 300)), CanStatus::kOk);
  EXPECT_EQ(port.inject(timed(0x13, 400)), CanStatus::kCapacityExceeded);
  EXPECT_EQ(port.bus_status().rx_dropped, 1U);
  TimedCanFrame buf[2];
  auto r = port.receive(buf, 0);
  ASSERT_EQ(r.status, CanStatus::kOk);
  ASSERT_EQ(r.count, 2U);
  EXPECT_EQ(buf[0].frame.id, 0x10U);
  EXPECT_EQ(buf[0].timestamp_us, 100);
  EXPECT_EQ(buf[1].frame.id, 0x11U);
  r = port.receive(buf, 0);
  ASSERT_EQ(r.count, 1U);
  EXPECT_EQ(buf[0].timestamp_us, 300);
  r = port.receive(buf, 10);
  EXPECT_EQ(r.status, CanStatus::kTimeout);
  EXPECT_EQ(r.count, 0U);
}

TEST(MemoryCanPort, GenericFirmwareCodeRunsAgainstIt) {
  MemoryCanPort<8, 2> port;
  for (std::uint32_t id = 0x100; id < 0x103; ++id)
    ASSERT_EQ(port.inject(timed(id, 0)), CanStatus::kOk);
  // Three frames in, TX queue holds two: the third is would-block and counted.
  EXPECT_EQ(forward_all(port), 2U);
  EXPECT_EQ(port.bus_status().tx_would_block, 1U);
  CanFrame out{};
  ASSERT_TRUE(port.take_transmitted(out));
  EXPECT_EQ(out.id, 0x101U);
  ASSERT_TRUE(port.take_transmitted(out));
  EXPECT_EQ(out.id, 0x102U);
  EXPECT_FALSE(port.take_transmitted(out));
}

TEST(MemoryCanPort, LostInterfaceAndBadFramesAreStatuses) {
  MemoryCanPort<2, 2> port;
  CanFrame bad{};
  bad.len = 9;
  EXPECT_EQ(port.transmit(bad), CanStatus::kInvalidArgument);
  port.set_bus_state(CanBusState::kInterfaceLost);
  EXPECT_EQ(port.transmit(CanFrame{}), CanStatus::kInterfaceLost);
  TimedCanFrame buf[1];
  EXPECT_EQ(port.receive(buf, 0).status, CanStatus::kInterfaceLost);
  EXPECT_EQ(port.receive(buf, 1, -1).status, CanStatus::kInvalidArgument);
}

TEST(CanFrameValid, FollowsTheCanAndCanFdRules) {
  CanFrame f{};
  f.len = 8;
  EXPECT_TRUE(sideslip::hal::can_frame_valid(f));
  f.len = 9;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
  f = CanFrame{};
  f.id = 0x7FF;
  EXPECT_TRUE(sideslip::hal::can_frame_valid(f));
  f.id = 0x800;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
  f.extended = true;
  f.id = 0x1FFFFFFF;
  EXPECT_TRUE(sideslip::hal::can_frame_valid(f));
  f.id = 0x20000000;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
  // CAN FD payload lengths: 0..8, 12, 16, 20, 24, 32, 48, 64 (DLC 0..15).
  f = CanFrame{};
  f.fd = true;
  int valid = 0;
  for (int len = 0; len <= 64; ++len) {
    f.len = static_cast<std::uint8_t>(len);
    if (sideslip::hal::can_frame_valid(f)) ++valid;
  }
  EXPECT_EQ(valid, 16);
  f.len = 65;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
  f.len = 8;
  f.remote = true;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
  f = CanFrame{};
  f.error = true;
  EXPECT_FALSE(sideslip::hal::can_frame_valid(f));
}

// The trait itself, on types that are never used through the base (so no assertion fires): each
// lacks one part of the contract. The build-level checks are can_port.rejects_* (CMakeLists.txt).
struct NotDerived {
  sideslip::hal::CanReceiveResult receive_impl(TimedCanFrame*, std::size_t, std::int32_t) {
    return {};
  }
  CanStatus transmit_impl(const CanFrame&) { return CanStatus::kOk; }
  sideslip::hal::CanBusStatus bus_status_impl() const { return {}; }
};
struct NoTransmit : CanPort<NoTransmit> {
  sideslip::hal::CanReceiveResult receive_impl(TimedCanFrame*, std::size_t, std::int32_t) {
    return {};
  }
  sideslip::hal::CanBusStatus bus_status_impl() const { return {}; }
};
struct WrongReceiveReturn : CanPort<WrongReceiveReturn> {
  std::size_t receive_impl(TimedCanFrame*, std::size_t, std::int32_t) { return 0; }
  CanStatus transmit_impl(const CanFrame&) { return CanStatus::kOk; }
  sideslip::hal::CanBusStatus bus_status_impl() const { return {}; }
};
class PrivateImpl : public CanPort<PrivateImpl> {
  sideslip::hal::CanReceiveResult receive_impl(TimedCanFrame*, std::size_t, std::int32_t) {
    return {};
  }
  CanStatus transmit_impl(const CanFrame&) { return CanStatus::kOk; }
  sideslip::hal::CanBusStatus bus_status_impl() const { return {}; }
};
static_assert(sideslip::hal::is_can_port_v<MemoryCanPort<2, 2>>);
static_assert(!sideslip::hal::is_can_port_v<NotDerived>);
static_assert(!sideslip::hal::is_can_port_v<NoTransmit>);
static_assert(!sideslip::hal::is_can_port_v<WrongReceiveReturn>);
static_assert(!sideslip::hal::is_can_port_v<PrivateImpl>);
static_assert(!sideslip::hal::is_can_port_v<int>);

}  // namespace
