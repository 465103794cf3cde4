// End-to-end (E2E) protection of CAN frames: CRC-8 SAE J1850 plus a 4-bit alive counter,
// modelled on AUTOSAR E2E profile 1 (portable: no heap, no exceptions, no virtual calls).
//
// Frame layout (every protected message, classic or FD, payload length >= 2):
//   byte 0        CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xor-out 0xFF, not reflected)
//   byte 1 [3:0]  alive counter 0..15, incremented by 1 per transmission, wraps 15 -> 0
//   byte 1 [7:4]  and bytes 2..len-1: signal data (covered by the CRC)
//
// CRC rule, exactly: one CRC-8 SAE J1850 computation over the byte string
//   data_id & 0xFF, data_id >> 8, payload[1], payload[2], ..., payload[len-1]
// i.e. the 16-bit data ID low byte first, then every payload byte after the CRC byte
// (counter nibble included). The data ID is never sent; it makes a frame of one message
// fail the CRC of another message with the same length and layout.
// This is "profile-1-like", not byte-compatible with an AUTOSAR P01 stack (P01 chains the
// CRC with different start values and configurable counter/CRC offsets); it interoperates
// only with this implementation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sideslip/hal/can_frame.hpp"

namespace sideslip::hal {

// ---------------------------------------------------------------------------------------------
// CRC-8 SAE J1850 (= AUTOSAR Crc_CalculateCRC8). Check value for "123456789" is 0x4B.
constexpr std::uint8_t kCrc8J1850Poly = 0x1DU;
constexpr std::uint8_t kCrc8J1850Init = 0xFFU;
constexpr std::uint8_t kCrc8J1850XorOut = 0xFFU;

namespace detail {
constexpr std::array<std::uint8_t, 256> make_crc8_j1850_table() noexcept {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t i = 0; i < table.size(); ++i) {
    auto crc = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      crc = ((crc & 0x80U) != 0U) ? static_cast<std::uint8_t>((crc << 1U) ^ kCrc8J1850Poly)
                                  : static_cast<std::uint8_t>(crc << 1U);
    }
    table[i] = crc;
  }
  return table;
}
// Table in read-only memory: 256 bytes, computed at compile time.
inline constexpr std::array<std::uint8_t, 256> kCrc8J1850Table = make_crc8_j1850_table();
}  // namespace detail

// Feeds bytes into a raw CRC register (no init, no xor-out), so a CRC can span several buffers.
constexpr std::uint8_t crc8_sae_j1850_update(std::uint8_t reg, const std::uint8_t* data,
                                             std::size_t len) noexcept {
  for (std::size_t i = 0; i < len; ++i) {
    reg = detail::kCrc8J1850Table[static_cast<std::uint8_t>(reg ^ data[i])];
  }
  return reg;
}

// Complete CRC-8 SAE J1850 of one buffer.
constexpr std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::size_t len) noexcept {
  return static_cast<std::uint8_t>(crc8_sae_j1850_update(kCrc8J1850Init, data, len) ^
                                   kCrc8J1850XorOut);
}

// ---------------------------------------------------------------------------------------------
// Protection (sender side).
constexpr std::uint8_t kE2eCrcByte = 0;
constexpr std::uint8_t kE2eCounterByte = 1;
constexpr std::uint8_t kE2eCounterMask = 0x0FU;
constexpr std::uint8_t kE2eCounterModulo = 16;
constexpr std::uint8_t kE2eMinPayload = 2;  // CRC byte + counter byte

// The CRC a protected frame must carry in byte 0 (see the rule at the top of this file).
// Lengths outside 2..64 are clamped so that no byte outside data[] is ever read; callers
// reject such frames before comparing CRCs.
constexpr std::uint8_t e2e_crc(const CanFrame& frame, std::uint16_t data_id) noexcept {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(data_id & 0xFFU),
                                    static_cast<std::uint8_t>(data_id >> 8U)};
  std::uint8_t reg = crc8_sae_j1850_update(kCrc8J1850Init, id_bytes, 2);
  const std::size_t len = frame.len > kCanFdMaxPayload ? kCanFdMaxPayload : frame.len;
  const std::size_t covered = len < kE2eMinPayload ? 0U : len - 1U;
  reg = crc8_sae_j1850_update(reg, &frame.data[1], covered);
  return static_cast<std::uint8_t>(reg ^ kCrc8J1850XorOut);
}

enum class E2eProtectStatus : std::uint8_t {
  ok,
  null_frame,        // frame pointer was null
  wrong_length,      // len < 2 or len > 64 (nowhere to put CRC and counter)
  not_a_data_frame,  // remote or error frame: no payload to protect
  invalid_counter,   // counter > 15
};

// Writes `counter` into the low nibble of byte 1 (the high nibble keeps its signal bits), then
// the CRC into byte 0. Call after all signals are packed. The frame is untouched on error.
constexpr E2eProtectStatus e2e_protect(CanFrame* frame, std::uint16_t data_id,
                                       std::uint8_t counter) noexcept {
  if (frame == nullptr) return E2eProtectStatus::null_frame;
  if (frame->remote || frame->error) return E2eProtectStatus::not_a_data_frame;
  if (frame->len < kE2eMinPayload || frame->len > kCanFdMaxPayload) {
    return E2eProtectStatus::wrong_length;
  }
  if (counter > kE2eCounterMask) return E2eProtectStatus::invalid_counter;
  frame->data[kE2eCounterByte] =
      static_cast<std::uint8_t>((frame->data[kE2eCounterByte] & 0xF0U) | counter);
  frame->data[kE2eCrcByte] = e2e_crc(*frame, data_id);
  return E2eProtectStatus::ok;
}

// Reads the alive counter of a (protected) frame; 0 for frames too short to carry one.
constexpr std::uint8_t e2e_counter(const CanFrame& frame) noexcept {
  return frame.len < kE2eMinPayload
             ? 0U
             : static_cast<std::uint8_t>(frame.data[kE2eCounterByte] & kE2eCounterMask);
}

// Sender state of one message: owns the alive counter so that the firmware cannot skip or
// repeat a value by mistake. The counter only advances when protection succeeded.
class E2eSender {
 public:
  explicit constexpr E2eSender(std::uint16_t data_id) noexcept : data_id_(data_id) {}

  constexpr E2eProtectStatus protect(CanFrame* frame) noexcept {
    const E2eProtectStatus status = e2e_protect(frame, data_id_, counter_);
    if (status == E2eProtectStatus::ok) {
      counter_ = static_cast<std::uint8_t>((counter_ + 1U) & kE2eCounterMask);
    }
    return status;
  }
  constexpr std::uint8_t next_counter() const noexcept { return counter_; }
  constexpr std::uint16_t data_id() const noexcept { return data_id_; }

 private:
  std::uint16_t data_id_;
  std::uint8_t counter_{0};
};

// ---------------------------------------------------------------------------------------------
// Reception (receiver side): one E2eReceiver per received message.

struct E2eConfig {
  std::uint16_t data_id{0};
  std::uint8_t length{8};             // expected payload bytes, kE2eMinPayload..64
  std::uint8_t max_delta_counter{2};  // accepted counter increments 1..N (N-1 lost frames); 1..14
  std::uint8_t min_ok_frames{2};      // consecutive good frames before valid again; >= 1
  std::int64_t timeout_us{30'000};    // no new data for longer than this -> timeout; > 0
  // While valid, up to this many consecutive bad frames (CRC, length, repeated counter) are
  // discarded without losing validity, as AUTOSAR's E2E state machine tolerates
  // MaxErrorStateValid errors: one corrupted frame on the bus must not blank a good signal.
  std::uint8_t max_errors_while_valid{2};
};

// Delta 15 is indistinguishable from "one step back", so at most 14 may be accepted.
constexpr std::uint8_t kE2eMaxAcceptedDelta = kE2eCounterModulo - 2U;

constexpr bool e2e_config_valid(const E2eConfig& config) noexcept {
  return config.length >= kE2eMinPayload && config.length <= kCanFdMaxPayload &&
         config.max_delta_counter >= 1U && config.max_delta_counter <= kE2eMaxAcceptedDelta &&
         config.min_ok_frames >= 1U && config.timeout_us > 0;
}

enum class E2eStatus : std::uint8_t {
  ok,                // frame good and message valid: use its data
  initializing,      // frame good, but fewer than min_ok_frames good frames since start/error
  crc_error,         // CRC mismatch (corruption, or a frame of another data ID)
  wrong_length,      // len != config.length, or a remote/error frame
  counter_repeated,  // same counter as the last good frame: stale data or stuck sender
  counter_jump,      // counter advanced by more than max_delta_counter: frames lost
  timeout,           // (poll only) no new data for more than timeout_us; a frame after such
                     // a gap enters the timeout, then is handled as a first frame
  config_error,      // E2eConfig rejected by e2e_config_valid(); nothing is evaluated
};

// Diagnostic counters, one per outcome (saturating at UINT32_MAX).
struct E2eCounters {
  std::uint32_t ok{0};
  std::uint32_t initializing{0};
  std::uint32_t crc_error{0};
  std::uint32_t wrong_length{0};
  std::uint32_t counter_repeated{0};
  std::uint32_t counter_jump{0};
  std::uint32_t timeout{0};      // timeout episodes (entering timeout), not polls
  std::uint32_t lost_frames{0};  // sum of (delta - 1) over accepted frames and jumps
};

// State machine, per frame (CRC and length must pass before the counter is looked at):
//   * No reference counter yet (start-up, or after a timeout): a good frame becomes the
//     reference and reports `initializing`; it does not count towards min_ok_frames,
//     because its counter could not be checked.
//   * delta = (counter - reference) mod 16:
//       0            -> counter_repeated (reference kept)
//       1..max_delta -> good: reference := counter, good_run += 1;
//                       ok if good_run >= min_ok_frames, else initializing
//       > max_delta  -> counter_jump: reference := counter (re-synchronise), good_run := 0
//   * crc_error / wrong_length: the counter byte is not trusted, reference kept.
//   * The erroneous frame's data is never used. A valid message stays valid through up to
//     max_errors_while_valid consecutive crc_error / wrong_length / counter_repeated frames;
//     one more (or any counter_jump, or a timeout) makes it invalid until min_ok_frames good
//     frames arrive again.
//   * Timeout: the clock starts at the first call (on_frame or poll) and restarts with every
//     frame carrying new data (good or jump). More than timeout_us without one -> timeout,
//     reference dropped (the sender's counter has moved on), recovery as at start-up. A frame
//     arriving after such a gap first counts the timeout, then is handled as a first frame.
class E2eReceiver {
 public:
  explicit constexpr E2eReceiver(const E2eConfig& config) noexcept
      : config_(config), config_ok_(e2e_config_valid(config)) {}
  // The default E2eConfig (so that receivers can live in arrays and be configured later).
  constexpr E2eReceiver() noexcept : E2eReceiver(E2eConfig{}) {}

  constexpr E2eStatus on_frame(const CanFrame& frame, std::int64_t now_us) noexcept {
    if (!config_ok_) return E2eStatus::config_error;
    start_clock(now_us);
    if (gap_exceeded(now_us)) enter_timeout();

    if (frame.remote || frame.error || frame.len != config_.length) {
      return fail(E2eStatus::wrong_length, &counters_.wrong_length);
    }
    if (frame.data[kE2eCrcByte] != e2e_crc(frame, config_.data_id)) {
      return fail(E2eStatus::crc_error, &counters_.crc_error);
    }
    const std::uint8_t counter = e2e_counter(frame);
    if (!has_reference_) {
      take_new_data(counter, now_us);
      return count(E2eStatus::initializing, &counters_.initializing);
    }
    const auto delta = static_cast<std::uint8_t>((counter - reference_) & kE2eCounterMask);
    if (delta == 0U) return fail(E2eStatus::counter_repeated, &counters_.counter_repeated);
    add_saturating(&counters_.lost_frames, static_cast<std::uint32_t>(delta - 1U));
    take_new_data(counter, now_us);
    if (delta > config_.max_delta_counter) {
      return fail(E2eStatus::counter_jump, &counters_.counter_jump);
    }
    error_run_ = 0;
    if (good_run_ < config_.min_ok_frames) ++good_run_;
    if (good_run_ >= config_.min_ok_frames) return count(E2eStatus::ok, &counters_.ok);
    return count(E2eStatus::initializing, &counters_.initializing);
  }

  // Call periodically (e.g. every cycle) to detect a silent message. Reports timeout while
  // timed out, otherwise ok when the message is valid and initializing when it is not.
  constexpr E2eStatus poll(std::int64_t now_us) noexcept {
    if (!config_ok_) return E2eStatus::config_error;
    start_clock(now_us);
    if (gap_exceeded(now_us)) enter_timeout();
    if (timed_out_) return E2eStatus::timeout;
    return valid() ? E2eStatus::ok : E2eStatus::initializing;
  }

  // True when the last frame's data may be used (min_ok_frames good frames in a row).
  constexpr bool valid() const noexcept {
    return config_ok_ && good_run_ >= config_.min_ok_frames && !timed_out_;
  }
  constexpr const E2eCounters& counters() const noexcept { return counters_; }
  constexpr const E2eConfig& config() const noexcept { return config_; }

  // Back to the start-up state (counters kept: they are lifetime diagnostics).
  constexpr void reset() noexcept {
    clock_started_ = false;
    has_reference_ = false;
    timed_out_ = false;
    good_run_ = 0;
    error_run_ = 0;
  }

 private:
  static constexpr void add_saturating(std::uint32_t* counter, std::uint32_t amount) noexcept {
    *counter = (*counter > UINT32_MAX - amount) ? UINT32_MAX : *counter + amount;
  }
  static constexpr E2eStatus count(E2eStatus status, std::uint32_t* counter) noexcept {
    add_saturating(counter, 1U);
    return status;
  }
  constexpr E2eStatus fail(E2eStatus status, std::uint32_t* counter) noexcept {
    const bool tolerated = status != E2eStatus::counter_jump &&
                           good_run_ >= config_.min_ok_frames &&
                           error_run_ < config_.max_errors_while_valid;
    if (tolerated) {
      ++error_run_;
    } else {
      good_run_ = 0;
      error_run_ = 0;
    }
    return count(status, counter);
  }
  constexpr void start_clock(std::int64_t now_us) noexcept {
    if (!clock_started_) {
      clock_started_ = true;
      last_new_data_us_ = now_us;
    }
  }
  // Written as a comparison of the elapsed time so that a clock stepping backwards never
  // times out, and so that no subtraction can overflow for extreme timestamps.
  constexpr bool gap_exceeded(std::int64_t now_us) const noexcept {
    if (now_us <= last_new_data_us_) return false;
    const auto elapsed =
        static_cast<std::uint64_t>(now_us) - static_cast<std::uint64_t>(last_new_data_us_);
    return elapsed > static_cast<std::uint64_t>(config_.timeout_us);
  }
  constexpr void enter_timeout() noexcept {
    if (!timed_out_) add_saturating(&counters_.timeout, 1U);
    timed_out_ = true;
    has_reference_ = false;
    good_run_ = 0;
    error_run_ = 0;
  }
  constexpr void take_new_data(std::uint8_t counter, std::int64_t now_us) noexcept {
    reference_ = counter;
    has_reference_ = true;
    timed_out_ = false;
    last_new_data_us_ = now_us;
  }

  E2eConfig config_;
  bool config_ok_;
  bool clock_started_{false};
  bool has_reference_{false};
  bool timed_out_{false};
  std::uint8_t reference_{0};
  std::uint8_t good_run_{0};
  std::uint8_t error_run_{0};  // consecutive bad frames while valid
  std::int64_t last_new_data_us_{0};
  E2eCounters counters_{};
};

}  // namespace sideslip::hal
