// A CAN / CAN FD frame as the portable layers see it (no OS types).
#pragma once

#include <cstdint>

namespace sideslip::hal {

constexpr std::uint8_t kCanMaxPayload = 8;
constexpr std::uint8_t kCanFdMaxPayload = 64;
constexpr std::uint32_t kCanStandardIdMask = 0x7FFU;
constexpr std::uint32_t kCanExtendedIdMask = 0x1FFFFFFFU;

// CAN FD flags as in the candump "##<flags>" nibble / Linux canfd_frame.flags.
constexpr std::uint8_t kCanFdFlagBrs = 0x01U;  // bit-rate switch
constexpr std::uint8_t kCanFdFlagEsi = 0x02U;  // error state indicator

struct CanFrame {
  std::uint32_t id{0};       // 11- or 29-bit identifier (no flag bits)
  std::uint8_t len{0};       // payload bytes: 0..8 classic, 0..64 FD
  bool extended{false};      // 29-bit identifier
  bool remote{false};        // remote transmission request (classic only)
  bool fd{false};            // CAN FD frame
  bool error{false};         // error frame (id holds the error class bits)
  std::uint8_t fd_flags{0};  // kCanFdFlag* (FD only)
  std::uint8_t data[kCanFdMaxPayload]{};
};

// Frame with its receive or transmit time, microseconds since an epoch.
struct TimedCanFrame {
  std::int64_t timestamp_us{0};
  CanFrame frame{};
};

}  // namespace sideslip::hal
