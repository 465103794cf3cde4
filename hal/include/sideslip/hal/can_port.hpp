// The portable CAN port that firmware/ talks to: receive a batch of timestamped
// frames, transmit one frame, read the bus status.
//
// Design: a CRTP base, not a virtual interface. Firmware is written as
//   template <class Port> void step(sideslip::hal::CanPort<Port>& can);
// so each call is resolved at compile time (inlinable, no vtable, no RTTI) and
// one binary links exactly one backend. The base only forwards to the derived
// class's *_impl functions and fixes their signatures; is_can_port<T> checks that a type
// provides them (detection idiom) and the base static_asserts it, so a backend that does not
// is rejected with a readable message (tests/can_port: can_port.rejects_* build bad backends).
// Backends: hal/linux (SocketCAN); a target MCU driver provides the same three
// functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "sideslip/hal/can_frame.hpp"

namespace sideslip::hal {

// Result of one port call. Everything fallible returns one of these.
enum class CanStatus : std::uint8_t {
  kOk = 0,
  kTimeout,           // receive: nothing arrived within the poll timeout
  kWouldBlock,        // transmit: TX queue full after the bounded retry (frame not sent)
  kInterfaceLost,     // interface went down / disappeared; the port re-opens it by itself
  kNoSuchInterface,   // open: no interface of that name
  kPermissionDenied,  // EPERM / EACCES
  kNotSupported,      // kernel/OS has no CAN (EAFNOSUPPORT) or the frame type is not enabled
  kInvalidArgument,   // bad frame (length, id) or bad configuration
  kCapacityExceeded,  // a fixed capacity (e.g. filter table) is too small
  kNotOpen,           // the port was never opened successfully
  kIoError,           // any other OS error (see the backend's last_error())
};

constexpr const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::kOk:
      return "ok";
    case CanStatus::kTimeout:
      return "timeout";
    case CanStatus::kWouldBlock:
      return "would block (tx queue full)";
    case CanStatus::kInterfaceLost:
      return "interface lost";
    case CanStatus::kNoSuchInterface:
      return "no such interface";
    case CanStatus::kPermissionDenied:
      return "permission denied";
    case CanStatus::kNotSupported:
      return "not supported";
    case CanStatus::kInvalidArgument:
      return "invalid argument";
    case CanStatus::kCapacityExceeded:
      return "capacity exceeded";
    case CanStatus::kNotOpen:
      return "not open";
    case CanStatus::kIoError:
      return "i/o error";
  }
  return "unknown";
}

// Controller state as ISO 11898-1 defines it, plus the port-level states.
enum class CanBusState : std::uint8_t {
  kErrorActive = 0,  // TEC and REC < 96
  kErrorWarning,     // TEC or REC >= 96
  kErrorPassive,     // TEC or REC >= 128
  kBusOff,           // TEC >= 256: controller no longer on the bus
  kRestarted,        // back from bus-off (controller restarted); error-active again
  kInterfaceLost,    // the OS interface is down or gone; re-open attempts are running
  kClosed,           // not open
};

constexpr const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::kErrorActive:
      return "error-active";
    case CanBusState::kErrorWarning:
      return "error-warning";
    case CanBusState::kErrorPassive:
      return "error-passive";
    case CanBusState::kBusOff:
      return "bus-off";
    case CanBusState::kRestarted:
      return "restarted";
    case CanBusState::kInterfaceLost:
      return "interface lost";
    case CanBusState::kClosed:
      return "closed";
  }
  return "unknown";
}

struct CanBusStatus {
  CanBusState state{CanBusState::kClosed};
  std::uint8_t tx_error_count{0};   // TEC as last reported by the controller (0 if unknown)
  std::uint8_t rx_error_count{0};   // REC as last reported by the controller (0 if unknown)
  std::uint32_t error_frames{0};    // error frames seen (all classes)
  std::uint32_t bus_off_count{0};   // transitions into bus-off
  std::uint32_t restart_count{0};   // controller restarts after bus-off
  std::uint32_t tx_would_block{0};  // transmits that gave up on a full queue (frames lost)
  std::uint32_t tx_retries{0};      // transmits that succeeded only after a retry
  std::uint32_t rx_dropped{0};      // frames the OS dropped (buffer overflow); SocketCAN
                                    // reports them with the next frame received
  std::uint32_t interface_lost_count{0};
  std::uint32_t reopen_count{0};       // successful re-opens after a loss
  std::uint32_t tx_confirmed{0};       // own frames echoed back by the driver (if enabled)
  std::int64_t last_tx_confirm_us{0};  // kernel timestamp of the last echoed own frame
};

struct CanReceiveResult {
  CanStatus status{CanStatus::kOk};
  std::size_t count{0};  // frames written to the caller's buffer (valid even if status != kOk)
};

template <class T>
struct is_can_port;

// CRTP base. Derived must provide (public):
//   CanReceiveResult receive_impl(TimedCanFrame* frames, std::size_t capacity,
//                                 std::int32_t timeout_ms);
//   CanStatus transmit_impl(const CanFrame& frame);
//   CanBusStatus bus_status_impl() const;
template <class Derived>
class CanPort {
 public:
  // Waits at most timeout_ms (0: do not wait, never negative) for the first
  // frame, then takes what is already queued, up to capacity frames. Frames are
  // in arrival order with the OS/driver receive timestamp (us since the Unix
  // epoch). kTimeout with count 0 when nothing arrived.
  CanReceiveResult receive(TimedCanFrame* frames, std::size_t capacity, std::int32_t timeout_ms) {
    return derived().receive_impl(frames, capacity, timeout_ms);
  }
  template <std::size_t N>
  CanReceiveResult receive(TimedCanFrame (&frames)[N], std::int32_t timeout_ms) {
    return derived().receive_impl(frames, N, timeout_ms);
  }
  // Queues one frame. kWouldBlock when the queue stays full after the backend's
  // bounded retry; the frame is then dropped and counted in tx_would_block.
  CanStatus transmit(const CanFrame& frame) { return derived().transmit_impl(frame); }
  CanBusStatus bus_status() const { return derived().bus_status_impl(); }

 protected:
  CanPort() = default;
  ~CanPort() = default;
  CanPort(const CanPort&) = default;
  CanPort& operator=(const CanPort&) = default;
  CanPort(CanPort&&) noexcept = default;
  CanPort& operator=(CanPort&&) noexcept = default;

 private:
  // Every forwarding call goes through here, so a backend that lacks an *_impl function (or has
  // one with another signature) is rejected with this message at its first use.
  static constexpr void check_backend() {
    static_assert(is_can_port<Derived>::value,
                  "is_can_port: the backend must derive from CanPort<Backend> and provide public "
                  "receive_impl(TimedCanFrame*, std::size_t, std::int32_t) -> CanReceiveResult, "
                  "transmit_impl(const CanFrame&) -> CanStatus and "
                  "bus_status_impl() const -> CanBusStatus");
  }
  Derived& derived() {
    check_backend();
    return static_cast<Derived&>(*this);
  }
  const Derived& derived() const {
    check_backend();
    return static_cast<const Derived&>(*this);
  }
};

namespace detail {
// Detection idiom (C++17 void_t): each trait is true only when the expression is well-formed on
// T and returns exactly the type CanPort forwards. The calls are made on public members, so a
// backend must declare its *_impl functions public (as SocketCanPort and MemoryCanPort do).
template <class T, class = void>
struct has_receive_impl : std::false_type {};
template <class T>
struct has_receive_impl<T, std::void_t<decltype(std::declval<T&>().receive_impl(
                               std::declval<TimedCanFrame*>(), std::declval<std::size_t>(),
                               std::declval<std::int32_t>()))>>
    : std::is_same<decltype(std::declval<T&>().receive_impl(std::declval<TimedCanFrame*>(),
                                                            std::declval<std::size_t>(),
                                                            std::declval<std::int32_t>())),
                   CanReceiveResult> {};

template <class T, class = void>
struct has_transmit_impl : std::false_type {};
template <class T>
struct has_transmit_impl<
    T, std::void_t<decltype(std::declval<T&>().transmit_impl(std::declval<const CanFrame&>()))>>
    : std::is_same<decltype(std::declval<T&>().transmit_impl(std::declval<const CanFrame&>())),
                   CanStatus> {};

// bus_status_impl must be callable on a const backend: CanPort::bus_status() is const.
template <class T, class = void>
struct has_bus_status_impl : std::false_type {};
template <class T>
struct has_bus_status_impl<T, std::void_t<decltype(std::declval<const T&>().bus_status_impl())>>
    : std::is_same<decltype(std::declval<const T&>().bus_status_impl()), CanBusStatus> {};
}  // namespace detail

// True when T derives from CanPort<T> and provides the three *_impl functions with the
// signatures above. Firmware templates static_assert it, so a backend that misses one fails
// with the assertion's message instead of an instantiation error deep inside CanPort.
template <class T>
struct is_can_port
    : std::conjunction<std::is_base_of<CanPort<T>, T>, detail::has_receive_impl<T>,
                       detail::has_transmit_impl<T>, detail::has_bus_status_impl<T>> {};
template <class T>
constexpr bool is_can_port_v = is_can_port<T>::value;

// Checks a frame against the CAN / CAN FD rules before it reaches a driver.
constexpr bool can_frame_valid(const CanFrame& f) {
  if (f.error) return false;  // error frames are generated by controllers, not sent
  if (f.id > (f.extended ? kCanExtendedIdMask : kCanStandardIdMask)) return false;
  if (f.fd) {
    if (f.remote) return false;  // CAN FD has no remote frames
    if (f.len > kCanFdMaxPayload) return false;
    // FD lengths: 0..8, 12, 16, 20, 24, 32, 48, 64
    return f.len <= 8 || f.len == 12 || f.len == 16 || f.len == 20 || f.len == 24 || f.len == 32 ||
           f.len == 48 || f.len == 64;
  }
  return f.len <= kCanMaxPayload;
}

}  // namespace sideslip::hal
