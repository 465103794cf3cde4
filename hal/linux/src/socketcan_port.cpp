// SocketCAN backend: see socketcan_port.hpp for the behaviour.
#include "sideslip/hal/linux/socketcan_port.hpp"

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace sideslip::hal::socketcan {
namespace {

std::int64_t mono_now_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::int64_t realtime_now_us() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

void sleep_us(std::int64_t us) {
  if (us <= 0) return;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / 1000000);
  ts.tv_nsec = static_cast<long>((us % 1000000) * 1000);
  while (::nanosleep(&ts, &ts) != 0 && errno == EINTR) {
  }
}

// strerror_r comes in a GNU (returns char*) and an XSI (returns int) flavour.
[[maybe_unused]] const char* pick_strerror(const char* gnu, const char* /*buf*/) {
  return gnu;
}
[[maybe_unused]] const char* pick_strerror(int /*xsi*/, const char* buf) {
  return buf;
}

bool is_lost_errno(int err) {
  return err == ENETDOWN || err == ENODEV || err == ENXIO;
}

CanStatus status_for_errno(int err) {
  switch (err) {
    case EPERM:
    case EACCES:
      return CanStatus::kPermissionDenied;
    case EAFNOSUPPORT:
    case EPROTONOSUPPORT:
    case ENOPROTOOPT:
      return CanStatus::kNotSupported;
    case ENODEV:
    case ENXIO:
      return CanStatus::kNoSuchInterface;
    case ENETDOWN:
      return CanStatus::kInterfaceLost;
    case EINVAL:
      return CanStatus::kInvalidArgument;
    case ENOBUFS:
    case EAGAIN:
      return CanStatus::kWouldBlock;
    default:
      return CanStatus::kIoError;
  }
}

}  // namespace

void UniqueFd::reset(int fd) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = fd;
}

CanStatus add_filter(SocketCanConfig& config, std::uint32_t id, std::uint32_t mask, bool extended) {
  if (config.filter_count >= kMaxFilters) return CanStatus::kCapacityExceeded;
  if (id > (extended ? kCanExtendedIdMask : kCanStandardIdMask)) {
    return CanStatus::kInvalidArgument;
  }
  config.filters[config.filter_count] = CanIdFilter{id, mask, extended};
  ++config.filter_count;
  return CanStatus::kOk;
}

CanStatus from_linux(const canfd_frame& in, std::size_t nbytes, CanFrame& out) {
  out = CanFrame{};
  if (nbytes != CAN_MTU && nbytes != CANFD_MTU) return CanStatus::kInvalidArgument;
  out.extended = (in.can_id & CAN_EFF_FLAG) != 0U;
  out.remote = (in.can_id & CAN_RTR_FLAG) != 0U;
  out.error = (in.can_id & CAN_ERR_FLAG) != 0U;
  if (out.error) {
    out.id = in.can_id & CAN_ERR_MASK;
  } else {
    out.id = in.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  out.fd = nbytes == CANFD_MTU;
  const std::size_t max_len = out.fd ? kCanFdMaxPayload : kCanMaxPayload;
  if (in.len > max_len) return CanStatus::kInvalidArgument;
  out.len = in.len;
  if (out.fd) {
    out.remote = false;
    out.fd_flags = static_cast<std::uint8_t>(in.flags & (CANFD_BRS | CANFD_ESI));
  }
  // A remote frame carries a length but no data.
  if (!out.remote) std::memcpy(out.data, in.data, out.len);
  return CanStatus::kOk;
}

CanStatus to_linux(const CanFrame& in, canfd_frame& out, std::size_t& nbytes) {
  out = canfd_frame{};
  if (!can_frame_valid(in)) return CanStatus::kInvalidArgument;
  out.can_id = in.id;
  if (in.extended) out.can_id |= CAN_EFF_FLAG;
  if (in.remote) out.can_id |= CAN_RTR_FLAG;
  out.len = in.len;
  if (in.fd) {
    out.flags = static_cast<std::uint8_t>(in.fd_flags & (CANFD_BRS | CANFD_ESI));
    nbytes = CANFD_MTU;
  } else {
    nbytes = CAN_MTU;
  }
  if (!in.remote) std::memcpy(out.data, in.data, in.len);
  return CanStatus::kOk;
}

void apply_error_frame(const CanFrame& frame, CanBusStatus& status) {
  if (!frame.error) return;
  ++status.error_frames;
  const std::uint32_t cls = frame.id;
  if ((cls & CAN_ERR_CNT) != 0U) {
    status.tx_error_count = frame.data[6];
    status.rx_error_count = frame.data[7];
  }
  // A restart notice brings the controller back to error-active; a later
  // controller state report then replaces it, bus-off wins over everything.
  if ((cls & CAN_ERR_RESTARTED) != 0U) {
    ++status.restart_count;
    status.state = CanBusState::kRestarted;
  }
  if ((cls & CAN_ERR_CRTL) != 0U) {
    const std::uint8_t crtl = frame.data[1];
    if ((crtl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      status.state = CanBusState::kErrorPassive;
    } else if ((crtl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0U) {
      status.state = CanBusState::kErrorWarning;
    } else if ((crtl & CAN_ERR_CRTL_ACTIVE) != 0U) {
      status.state = CanBusState::kErrorActive;
    }
  }
  if ((cls & CAN_ERR_BUSOFF) != 0U) {
    if (status.state != CanBusState::kBusOff) ++status.bus_off_count;
    status.state = CanBusState::kBusOff;
  }
}

SocketCanPort& SocketCanPort::operator=(SocketCanPort&& other) noexcept {
  if (this == &other) return *this;
  config_ = other.config_;
  std::memcpy(name_, other.name_, sizeof(name_));
  config_.interface_name = name_;
  fd_ = static_cast<UniqueFd&&>(other.fd_);
  fd_enabled_ = other.fd_enabled_;
  state_ = other.state_;
  status_ = other.status_;
  next_reopen_mono_us_ = other.next_reopen_mono_us_;
  last_drop_counter_ = other.last_drop_counter_;
  std::memcpy(error_text_, other.error_text_, sizeof(error_text_));
  other.state_ = CanBusState::kClosed;
  other.status_.state = CanBusState::kClosed;
  return *this;
}

CanStatus SocketCanPort::set_error(CanStatus status, int err, const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(error_text_, sizeof(error_text_), fmt, args);
  va_end(args);
  if (err != 0 && n >= 0 && static_cast<std::size_t>(n) < sizeof(error_text_)) {
    char buf[128]{};
    const char* text = pick_strerror(::strerror_r(err, buf, sizeof(buf)), buf);
    std::snprintf(error_text_ + n, sizeof(error_text_) - static_cast<std::size_t>(n), ": %s", text);
  }
  return status;
}

CanStatus SocketCanPort::open(const SocketCanConfig& config) {
  close();
  error_text_[0] = '\0';
  if (config.interface_name == nullptr || config.interface_name[0] == '\0') {
    return set_error(CanStatus::kInvalidArgument, 0, "socketcan: empty interface name");
  }
  if (std::strlen(config.interface_name) >= kInterfaceNameMax) {
    return set_error(CanStatus::kInvalidArgument, 0,
                     "socketcan: interface name '%s' longer than %zu characters",
                     config.interface_name, kInterfaceNameMax - 1);
  }
  if (config.filter_count > kMaxFilters) {
    return set_error(CanStatus::kCapacityExceeded, 0,
                     "socketcan: %zu filters configured, at most %zu", config.filter_count,
                     kMaxFilters);
  }
  if (config.reopen_interval_ms < 0 || config.tx_retry_wait_us < 0 ||
      config.receive_buffer_bytes < 0) {
    return set_error(CanStatus::kInvalidArgument, 0,
                     "socketcan: negative interval, retry wait or buffer size");
  }
  config_ = config;
  std::memcpy(name_, config.interface_name, std::strlen(config.interface_name) + 1);
  config_.interface_name = name_;
  status_ = CanBusStatus{};
  const CanStatus s = open_socket(true);
  if (s == CanStatus::kOk) {
    state_ = CanBusState::kErrorActive;
  } else if (s == CanStatus::kInterfaceLost) {
    state_ = CanBusState::kInterfaceLost;
    ++status_.interface_lost_count;
    next_reopen_mono_us_ = mono_now_us() + config_.reopen_interval_ms * std::int64_t{1000};
  } else {
    state_ = CanBusState::kClosed;
  }
  status_.state = state_;
  return s;
}

void SocketCanPort::close() {
  fd_.reset();
  state_ = CanBusState::kClosed;
  status_.state = CanBusState::kClosed;
}

// Creates, configures and binds the socket. initial: errors from the first
// open are hard errors; on a re-open "not there yet" keeps the port lost.
CanStatus SocketCanPort::open_socket(bool initial) {
  fd_.reset();
  UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW));
  if (!fd.valid()) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT) {
      return set_error(CanStatus::kNotSupported, err,
                       "socketcan: socket(PF_CAN, SOCK_RAW, CAN_RAW) for '%s' failed: this "
                       "kernel has no CAN support (load can, can-raw; or use scripts/vcan-run)",
                       name_);
    }
    return set_error(status_for_errno(err), err, "socketcan: socket(PF_CAN) for '%s' failed",
                     name_);
  }
  const unsigned int ifindex = ::if_nametoindex(name_);
  if (ifindex == 0U) {
    const int err = errno;
    const CanStatus s =
        (err == ENODEV || err == ENXIO) ? CanStatus::kNoSuchInterface : status_for_errno(err);
    set_error(s, err, "socketcan: interface '%s' not found", name_);
    return (initial || s != CanStatus::kNoSuchInterface) ? s : CanStatus::kInterfaceLost;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name_, std::strlen(name_) + 1);
  if (::ioctl(fd.get(), SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    return set_error(CanStatus::kInvalidArgument, 0,
                     "socketcan: interface '%s' is not a CAN interface (link type %u)", name_,
                     static_cast<unsigned>(ifr.ifr_hwaddr.sa_family));
  }

  if (config_.filter_count > 0) {
    can_filter filters[kMaxFilters]{};
    for (std::size_t i = 0; i < config_.filter_count; ++i) {
      const CanIdFilter& f = config_.filters[i];
      if (f.extended) {
        filters[i].can_id = (f.id & CAN_EFF_MASK) | CAN_EFF_FLAG;
        filters[i].can_mask = (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG;
      } else {
        filters[i].can_id = f.id & CAN_SFF_MASK;
        filters[i].can_mask = (f.mask & CAN_SFF_MASK) | CAN_EFF_FLAG;
      }
    }
    const auto len = static_cast<socklen_t>(sizeof(can_filter) * config_.filter_count);
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FILTER, filters, len) != 0) {
      const int err = errno;
      return set_error(status_for_errno(err), err,
                       "socketcan: setsockopt(CAN_RAW_FILTER, %zu filters) on '%s' failed",
                       config_.filter_count, name_);
    }
  }
  const can_err_mask_t err_mask = config_.error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0) {
    const int err = errno;
    return set_error(status_for_errno(err), err,
                     "socketcan: setsockopt(CAN_RAW_ERR_FILTER) on '%s' failed", name_);
  }
  fd_enabled_ = false;
  if (config_.enable_fd) {
    const int on = 1;
    // Older kernels lack CAN FD (ENOPROTOOPT): classic frames still work.
    fd_enabled_ = ::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on)) == 0;
  }
  if (config_.confirm_own_tx) {
    const int on = 1;
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof(on)) != 0) {
      const int err = errno;
      return set_error(status_for_errno(err), err,
                       "socketcan: setsockopt(CAN_RAW_RECV_OWN_MSGS) on '%s' failed", name_);
    }
  }
  {
    const int on = 1;
    if (::setsockopt(fd.get(), SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on)) != 0) {
      const int err = errno;
      return set_error(status_for_errno(err), err,
                       "socketcan: setsockopt(SO_TIMESTAMPNS) on '%s' failed", name_);
    }
    // The kernel's drop counter tells us about receive-buffer overflows.
    (void)::setsockopt(fd.get(), SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on));
  }
  if (config_.receive_buffer_bytes > 0) {
    const int bytes = config_.receive_buffer_bytes;
    // SO_RCVBUFFORCE (CAP_NET_ADMIN) may exceed net.core.rmem_max; else the capped SO_RCVBUF.
    if (::setsockopt(fd.get(), SOL_SOCKET, SO_RCVBUFFORCE, &bytes, sizeof(bytes)) != 0 &&
        ::setsockopt(fd.get(), SOL_SOCKET, SO_RCVBUF, &bytes, sizeof(bytes)) != 0) {
      const int err = errno;
      return set_error(status_for_errno(err), err,
                       "socketcan: setsockopt(SO_RCVBUF, %d) on '%s' failed", bytes, name_);
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    if (!initial && is_lost_errno(err)) {
      set_error(CanStatus::kInterfaceLost, err, "socketcan: bind to '%s' failed", name_);
      return CanStatus::kInterfaceLost;
    }
    return set_error(status_for_errno(err), err, "socketcan: bind to '%s' (ifindex %u) failed",
                     name_, ifindex);
  }
  // A bound socket on a down interface receives nothing: treat it as lost.
  std::memset(&ifr, 0, sizeof(ifr));
  std::memcpy(ifr.ifr_name, name_, std::strlen(name_) + 1);
  if (::ioctl(fd.get(), SIOCGIFFLAGS, &ifr) != 0) {
    const int err = errno;
    if (is_lost_errno(err)) {
      set_error(CanStatus::kInterfaceLost, err, "socketcan: interface '%s' vanished", name_);
      return CanStatus::kInterfaceLost;
    }
    return set_error(status_for_errno(err), err, "socketcan: SIOCGIFFLAGS on '%s' failed", name_);
  }
  fd_ = static_cast<UniqueFd&&>(fd);
  last_drop_counter_ = 0;
  if ((static_cast<unsigned>(ifr.ifr_flags) & IFF_UP) == 0U) {
    set_error(CanStatus::kInterfaceLost, 0, "socketcan: interface '%s' is down", name_);
    fd_.reset();
    return CanStatus::kInterfaceLost;
  }
  return CanStatus::kOk;
}

CanStatus SocketCanPort::mark_lost(int err, const char* where) {
  fd_.reset();
  if (state_ != CanBusState::kInterfaceLost) ++status_.interface_lost_count;
  state_ = CanBusState::kInterfaceLost;
  status_.state = state_;
  // First re-open attempt right away on the next poll: a quick down/up is
  // then recovered within one call.
  next_reopen_mono_us_ = mono_now_us();
  return set_error(CanStatus::kInterfaceLost, err, "socketcan: interface '%s' lost (%s)", name_,
                   where);
}

CanStatus SocketCanPort::poll_reopen() {
  if (state_ == CanBusState::kClosed) return CanStatus::kNotOpen;
  if (state_ != CanBusState::kInterfaceLost) return CanStatus::kOk;
  const std::int64_t now = mono_now_us();
  if (now < next_reopen_mono_us_) return CanStatus::kInterfaceLost;
  next_reopen_mono_us_ = now + config_.reopen_interval_ms * std::int64_t{1000};
  const CanStatus s = open_socket(false);
  if (s != CanStatus::kOk) {
    // Still gone (or now failing for another reason): stay lost, keep trying.
    return CanStatus::kInterfaceLost;
  }
  state_ = CanBusState::kErrorActive;
  status_.state = state_;
  ++status_.reopen_count;
  error_text_[0] = '\0';
  return CanStatus::kOk;
}

CanReceiveResult SocketCanPort::receive_impl(TimedCanFrame* frames, std::size_t capacity,
                                             std::int32_t timeout_ms) {
  CanReceiveResult result{};
  if (state_ == CanBusState::kClosed) return {CanStatus::kNotOpen, 0};
  if (frames == nullptr || capacity == 0 || timeout_ms < 0) {
    set_error(CanStatus::kInvalidArgument, 0,
              "socketcan: receive needs a buffer, capacity > 0 and timeout >= 0");
    return {CanStatus::kInvalidArgument, 0};
  }
  const std::int64_t deadline = mono_now_us() + timeout_ms * std::int64_t{1000};
  for (;;) {
    const std::int64_t now = mono_now_us();
    if (state_ == CanBusState::kInterfaceLost) {
      if (poll_reopen() != CanStatus::kOk) {
        if (now >= deadline) return {CanStatus::kInterfaceLost, 0};
        const std::int64_t wake = next_reopen_mono_us_ < deadline ? next_reopen_mono_us_ : deadline;
        sleep_us(wake - now);
        continue;
      }
    }
    const std::int64_t remaining_us = deadline > now ? deadline - now : 0;
    pollfd pfd{fd_.get(), POLLIN, 0};
    // Round up so that a 1 ms timeout does not become a busy 0 ms poll.
    const int wait_ms = static_cast<int>((remaining_us + 999) / 1000);
    const int pr = ::poll(&pfd, 1, wait_ms);
    if (pr < 0) {
      const int err = errno;
      if (err == EINTR) continue;
      return {set_error(CanStatus::kIoError, err, "socketcan: poll on '%s' failed", name_), 0};
    }
    if (pr == 0) {
      if (mono_now_us() >= deadline) return {CanStatus::kTimeout, 0};
      continue;
    }
    // Drain what is queued, up to capacity.
    while (result.count < capacity) {
      canfd_frame raw{};
      iovec iov{&raw, sizeof(raw)};
      alignas(
          cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control;
      msg.msg_controllen = sizeof(control);
      const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_DONTWAIT);
      if (n < 0) {
        const int err = errno;
        if (err == EINTR) continue;
        if (err == EAGAIN) break;
        if (is_lost_errno(err)) {
          return {mark_lost(err, "recvmsg"), result.count};
        }
        return {set_error(CanStatus::kIoError, err, "socketcan: recvmsg on '%s' failed", name_),
                result.count};
      }
      std::int64_t ts_us = -1;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) continue;
        if (c->cmsg_type == SO_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
          ts_us = static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t drops = 0;
          std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
          // Cumulative counter of this socket; count only the increase.
          status_.rx_dropped += drops - last_drop_counter_;
          last_drop_counter_ = drops;
        }
      }
      if (ts_us < 0) ts_us = realtime_now_us();  // no kernel stamp: best effort
      CanFrame frame{};
      if (from_linux(raw, static_cast<std::size_t>(n), frame) != CanStatus::kOk) {
        continue;  // not a CAN frame of a known size: ignore
      }
      if ((msg.msg_flags & MSG_CONFIRM) != 0) {
        // Our own frame, echoed when the driver sent it: its timestamp is the TX time.
        ++status_.tx_confirmed;
        status_.last_tx_confirm_us = ts_us;
        continue;
      }
      if (frame.error) {
        apply_error_frame(frame, status_);
        state_ = status_.state;
        if (!config_.deliver_error_frames) continue;
      }
      frames[result.count].timestamp_us = ts_us;
      frames[result.count].frame = frame;
      ++result.count;
    }
    if (result.count > 0) return result;
    if (mono_now_us() >= deadline) return {CanStatus::kTimeout, 0};
  }
}

CanStatus SocketCanPort::transmit_impl(const CanFrame& frame) {
  if (state_ == CanBusState::kClosed) return CanStatus::kNotOpen;
  if (state_ == CanBusState::kInterfaceLost) {
    if (poll_reopen() != CanStatus::kOk) return CanStatus::kInterfaceLost;
  }
  canfd_frame raw{};
  std::size_t nbytes = 0;
  if (to_linux(frame, raw, nbytes) != CanStatus::kOk) {
    return set_error(
        CanStatus::kInvalidArgument, 0,
        "socketcan: invalid frame id 0x%X len %u (fd=%d ext=%d rtr=%d err=%d) for '%s'", frame.id,
        static_cast<unsigned>(frame.len), frame.fd ? 1 : 0, frame.extended ? 1 : 0,
        frame.remote ? 1 : 0, frame.error ? 1 : 0, name_);
  }
  if (frame.fd && !fd_enabled_) {
    return set_error(CanStatus::kNotSupported, 0,
                     "socketcan: CAN FD frame 0x%X but CAN FD is not enabled on '%s'", frame.id,
                     name_);
  }
  for (unsigned attempt = 0;; ++attempt) {
    const ssize_t n = ::write(fd_.get(), &raw, nbytes);
    if (n == static_cast<ssize_t>(nbytes)) {
      if (attempt > 0) ++status_.tx_retries;
      return CanStatus::kOk;
    }
    const int err = n < 0 ? errno : EIO;
    if (err == EINTR) continue;
    if (err == ENOBUFS || err == EAGAIN) {
      // Queue full: a few short waits, then give up so the caller's cycle is not stalled.
      if (attempt < config_.tx_retry_count) {
        sleep_us(config_.tx_retry_wait_us);
        continue;
      }
      ++status_.tx_would_block;
      return set_error(CanStatus::kWouldBlock, err,
                       "socketcan: TX queue of '%s' full, frame 0x%X dropped after %u retries",
                       name_, frame.id, attempt);
    }
    if (is_lost_errno(err)) return mark_lost(err, "write");
    return set_error(status_for_errno(err), err, "socketcan: write of frame 0x%X to '%s' failed",
                     frame.id, name_);
  }
}

}  // namespace sideslip::hal::socketcan
