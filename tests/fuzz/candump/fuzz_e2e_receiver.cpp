// Fuzzes the E2E receiver with arbitrary configurations and event sequences (frames that are
// random, correctly protected, replayed or corrupted; polls; clock jumps). Checks that the
// diagnostic counters account for every frame, that `ok` is only ever reported for a frame
// with the configured length and a correct CRC, and that valid() agrees with poll().
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "sideslip/hal/e2e.hpp"

namespace {

using sideslip::hal::CanFrame;
using sideslip::hal::E2eStatus;

void check(bool ok) {
  if (!ok) std::abort();
}

class Input {
 public:
  Input(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return pos_ >= size_; }
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0U; }
  std::uint16_t u16() {
    const std::uint8_t lo = byte();  // two statements: operand order would be unspecified
    const std::uint8_t hi = byte();
    return static_cast<std::uint16_t>(lo | (hi << 8U));
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_{0};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  sideslip::hal::E2eConfig config;
  config.data_id = in.u16();
  config.length = in.byte();
  config.max_delta_counter = in.byte();
  config.min_ok_frames = in.byte();
  config.timeout_us = static_cast<std::int64_t>(in.u16()) * 100 - 1000;  // may be <= 0
  sideslip::hal::E2eReceiver rx(config);
  sideslip::hal::E2eSender tx(config.data_id);
  const bool config_ok = sideslip::hal::e2e_config_valid(config);

  std::int64_t now_us = 0;
  std::uint32_t frames = 0;
  CanFrame last{};
  while (!in.empty()) {
    const std::uint8_t op = in.byte();
    now_us += static_cast<std::int64_t>(in.byte()) * 500;
    if ((op & 0x0FU) == 0x0FU) now_us = -now_us;  // clock steps (even backwards)
    E2eStatus status = E2eStatus::initializing;
    CanFrame frame{};
    switch (op >> 6U) {
      case 0:  // poll
        status = rx.poll(now_us);
        check(config_ok ? (status == E2eStatus::ok) == rx.valid()
                        : status == E2eStatus::config_error);
        continue;
      case 1:  // correctly protected frame of the configured length (or a random one)
        frame.len = (op & 0x20U) != 0U ? static_cast<std::uint8_t>(in.byte() % 65U) : config.length;
        if (frame.len > sideslip::hal::kCanFdMaxPayload)
          frame.len = sideslip::hal::kCanFdMaxPayload;
        for (std::uint8_t i = 0; i < frame.len; ++i) frame.data[i] = in.byte();
        (void)tx.protect(&frame);
        break;
      case 2:  // replay of the last frame, possibly with one bit flipped
        frame = last;
        if ((op & 0x20U) != 0U && frame.len > 0U) {
          const std::uint8_t bit = in.byte();
          frame.data[(bit >> 3U) % frame.len] ^= static_cast<std::uint8_t>(1U << (bit & 7U));
        }
        break;
      default:  // raw bytes, with remote/error flags from op
        frame.len = static_cast<std::uint8_t>(in.byte() % 65U);
        frame.remote = (op & 0x01U) != 0U;
        frame.error = (op & 0x02U) != 0U;
        for (std::uint8_t i = 0; i < frame.len; ++i) frame.data[i] = in.byte();
        break;
    }
    last = frame;
    status = rx.on_frame(frame, now_us);
    if (!config_ok) {
      check(status == E2eStatus::config_error);
      continue;
    }
    ++frames;
    check(status != E2eStatus::timeout && status != E2eStatus::config_error);
    if (status == E2eStatus::ok) {
      check(frame.len == config.length && !frame.remote && !frame.error);
      check(frame.data[0] == sideslip::hal::e2e_crc(frame, config.data_id));
      check(rx.valid());
    }
    const auto& c = rx.counters();
    check(c.ok + c.initializing + c.crc_error + c.wrong_length + c.counter_repeated +
              c.counter_jump ==
          frames);
  }
  return 0;
}
