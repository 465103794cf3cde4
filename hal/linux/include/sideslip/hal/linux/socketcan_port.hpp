// SocketCAN (Linux CAN_RAW) backend of sideslip::hal::CanPort.
//
// One SocketCanPort owns one non-blocking CAN_RAW socket bound to an interface
// by name. It installs kernel ID filters (CAN_RAW_FILTER), takes kernel receive
// timestamps (SO_TIMESTAMPNS via recvmsg/cmsg), maps controller error frames
// (CAN_RAW_ERR_FILTER) to CanBusStatus, enables CAN FD (CAN_RAW_FD_FRAMES) when
// the kernel has it, handles a full TX queue (ENOBUFS/EAGAIN) with a bounded
// retry, and survives the interface going down or being deleted: the port then
// reports kInterfaceLost and re-opens the interface by name from receive()
// (rate-limited) once it is back and up. No exceptions, no heap: every call
// returns a CanStatus and last_error() holds a message with errno text.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>

#include "sideslip/hal/can_frame.hpp"
#include "sideslip/hal/can_port.hpp"

namespace sideslip::hal::socketcan {

constexpr std::size_t kMaxFilters = 32;
constexpr std::size_t kInterfaceNameMax = 16;  // IFNAMSIZ including the terminator
constexpr std::size_t kErrorTextMax = 256;

// Receive frames whose (id & mask) == (filter.id & mask). A standard filter never
// matches an extended frame and vice versa.
struct CanIdFilter {
  std::uint32_t id{0};
  std::uint32_t mask{kCanExtendedIdMask};
  bool extended{false};
};

struct SocketCanConfig {
  const char* interface_name{"can0"};
  CanIdFilter filters[kMaxFilters]{};
  std::size_t filter_count{0};  // 0: receive every ID
  bool enable_fd{true};         // CAN FD frames if the kernel supports it (else classic only)
  std::uint32_t error_mask{CAN_ERR_MASK};  // error classes to receive (CAN_ERR_* bits)
  bool deliver_error_frames{false};        // also hand error frames to receive()
  bool confirm_own_tx{false};              // kernel echoes own frames -> tx_confirmed/timestamp
  std::int32_t reopen_interval_ms{200};    // minimum time between re-open attempts
  std::uint8_t tx_retry_count{3};          // extra write attempts on ENOBUFS/EAGAIN
  std::int32_t tx_retry_wait_us{100};      // sleep between those attempts
  std::int32_t receive_buffer_bytes{0};    // SO_RCVBUF; 0 keeps the kernel default
};

// Adds an ID filter; kCapacityExceeded when kMaxFilters are in use.
CanStatus add_filter(SocketCanConfig& config, std::uint32_t id, std::uint32_t mask, bool extended);

// Owns a file descriptor; closes it on destruction. Movable, not copyable.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { reset(); }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  UniqueFd(UniqueFd&& other) noexcept : fd_(other.release()) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    if (this != &other) {
      reset();
      fd_ = other.release();
    }
    return *this;
  }
  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }
  void reset(int fd = -1);

 private:
  int fd_{-1};
};

class SocketCanPort : public CanPort<SocketCanPort> {
 public:
  SocketCanPort() = default;
  ~SocketCanPort() = default;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;
  // The moved-from port is left closed.
  SocketCanPort(SocketCanPort&& other) noexcept { *this = static_cast<SocketCanPort&&>(other); }
  SocketCanPort& operator=(SocketCanPort&& other) noexcept;

  // kOk: bound and the interface is up. kInterfaceLost: configured, but the
  // interface is down; receive() keeps trying to re-open it. Anything else is a
  // hard error (no such interface, not a CAN interface, no AF_CAN in the
  // kernel, permissions, bad config); the port stays closed and last_error()
  // says why.
  CanStatus open(const SocketCanConfig& config);
  void close();
  bool is_open() const { return state_ != CanBusState::kClosed; }

  // One re-open attempt if the interface is lost and reopen_interval_ms has
  // passed since the last one (receive() calls this itself).
  CanStatus poll_reopen();

  // Text of the last error (empty if none): what failed, on which interface, errno text.
  const char* last_error() const { return error_text_; }
  // The socket (for an outer poll/epoll loop); -1 while lost or closed.
  int native_handle() const { return fd_.get(); }
  bool fd_frames_enabled() const { return fd_enabled_; }
  const char* interface_name() const { return name_; }

  // CanPort interface.
  CanReceiveResult receive_impl(TimedCanFrame* frames, std::size_t capacity,
                                std::int32_t timeout_ms);
  CanStatus transmit_impl(const CanFrame& frame);
  CanBusStatus bus_status_impl() const { return status_; }

 private:
  CanStatus open_socket(bool initial);
  CanStatus mark_lost(int err, const char* where);
  CanStatus set_error(CanStatus status, int err, const char* fmt, ...)
      __attribute__((format(printf, 4, 5)));

  SocketCanConfig config_{};
  char name_[kInterfaceNameMax]{};
  UniqueFd fd_{};
  bool fd_enabled_{false};
  CanBusState state_{CanBusState::kClosed};
  CanBusStatus status_{};
  std::int64_t next_reopen_mono_us_{0};
  std::uint32_t last_drop_counter_{0};
  char error_text_[kErrorTextMax]{};
};

// Pure helpers, exposed for unit tests (no socket needed).

// Linux frame -> portable frame. nbytes is what read() returned (CAN_MTU or
// CANFD_MTU). kInvalidArgument for a short or malformed frame.
CanStatus from_linux(const canfd_frame& in, std::size_t nbytes, CanFrame& out);
// Portable frame -> Linux frame; nbytes receives CAN_MTU or CANFD_MTU.
CanStatus to_linux(const CanFrame& in, canfd_frame& out, std::size_t& nbytes);
// Applies one error frame (frame.error, id = CAN_ERR_* class bits, data as in
// linux/can/error.h) to the bus status.
void apply_error_frame(const CanFrame& frame, CanBusStatus& status);

}  // namespace sideslip::hal::socketcan
