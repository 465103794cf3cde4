// libFuzzer target for the ECU-side codec. Input layout:
//   bytes 0..3 CAN ID (little endian, masked to 29 bits), byte 4 flags (bit 0 extended, 1 FD,
//   2 remote, 3 error), byte 5 payload length (as received: may be bogus), bytes 6.. payload.
// Properties (trap on violation): decoding never reads outside the frame; whatever decodes
// re-encodes without rejection; re-decoding that frame yields only kOk / kInvalid signals
// (the encoder clamps into range) and the same bits for every signal that was kOk.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "sideslip/dbc/sideslip_dbc.hpp"

namespace hal = sideslip::hal;

namespace {

template <typename Scalar>
void check_messages(const hal::CanFrame& frame) {
  sideslip::bus::for_each_message([&](auto message) {
    using M = decltype(message);
    typename M::template Values<Scalar> v{};
    const hal::DecodeStatus ds = M::decode(frame, &v);
    if (ds != hal::DecodeStatus::kOk && ds != hal::DecodeStatus::kSignalNotOk) return;
    hal::CanFrame out{};
    const hal::EncodeStatus es = M::encode(v, &out);
    if (es != hal::EncodeStatus::kOk && es != hal::EncodeStatus::kSaturated) __builtin_trap();
    if (ds == hal::DecodeStatus::kOk && es != hal::EncodeStatus::kOk) __builtin_trap();
    typename M::template Values<Scalar> again{};
    const hal::DecodeStatus ds2 = M::decode(out, &again);
    if (ds2 != hal::DecodeStatus::kOk && ds2 != hal::DecodeStatus::kSignalNotOk) __builtin_trap();
    for (std::size_t i = 0; i < M::kSignalCount; ++i) {
      const hal::SignalDescriptor& d = M::kSignals[i];
      std::uint64_t a = 0;
      std::uint64_t b = 0;
      if (!hal::extract_raw(frame.data, M::kDlc, d.layout, &a)) __builtin_trap();
      if (!hal::extract_raw(out.data, M::kDlc, d.layout, &b)) __builtin_trap();
      const hal::SignalStatus sa = hal::classify_raw(d, a);
      const hal::SignalStatus sb = hal::classify_raw(d, b);
      if (sb != hal::SignalStatus::kOk && sb != hal::SignalStatus::kInvalid) __builtin_trap();
      if (sa == hal::SignalStatus::kInvalid && b != a) __builtin_trap();
      // In-range raw values survive a float/double round trip only while the Scalar holds
      // the raw integer exactly (all signals of this bus have <= 16 bits).
      if (sa == hal::SignalStatus::kOk && d.layout.length <= 16U && b != a) __builtin_trap();
    }
  });
}

void check_raw_layout(const std::uint8_t* data, std::size_t size) {
  if (size < 4) return;
  hal::SignalLayout l{};
  l.start_bit = static_cast<std::uint16_t>(data[0] | ((data[1] & 0x01U) << 8U));
  l.length = data[2];
  l.byte_order = (data[3] & 1U) != 0U ? hal::ByteOrder::kBigEndian : hal::ByteOrder::kLittleEndian;
  l.is_signed = (data[3] & 2U) != 0U;
  std::uint8_t buf[hal::kCanFdMaxPayload] = {};
  const std::size_t len = size - 4 < sizeof buf ? size - 4 : sizeof buf;
  std::memcpy(buf, data + 4, len);
  std::uint64_t raw = 0;
  const bool fits = hal::layout_fits(l, len);
  if (hal::extract_raw(buf, len, l, &raw) != fits) __builtin_trap();
  if (!fits) return;
  std::uint8_t copy[hal::kCanFdMaxPayload];
  std::memcpy(copy, buf, len);
  if (!hal::insert_raw(copy, len, l, raw)) __builtin_trap();
  if (std::memcmp(copy, buf, len) != 0) __builtin_trap();  // writing back what was read
  const hal::SignalDescriptor d = hal::make_signal("F", l, 0.5, -3.0, 0.0, 0.0, false, 0);
  double v = 0;
  (void)hal::decode_signal(d, buf, len, &v);
  (void)hal::encode_signal(d, v, hal::SignalStatus::kOk, copy, len);
  float f = 0;
  (void)hal::decode_signal(d, buf, len, &f);
  (void)hal::encode_signal(d, f * 3.0F, hal::SignalStatus::kOk, copy, len);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_raw_layout(data, size);
  if (size < 6) return 0;
  hal::CanFrame frame{};
  frame.id = (static_cast<std::uint32_t>(data[0]) | (static_cast<std::uint32_t>(data[1]) << 8U) |
              (static_cast<std::uint32_t>(data[2]) << 16U) |
              (static_cast<std::uint32_t>(data[3]) << 24U)) &
             hal::kCanExtendedIdMask;
  frame.extended = (data[4] & 1U) != 0U;
  frame.fd = (data[4] & 2U) != 0U;
  frame.remote = (data[4] & 4U) != 0U;
  frame.error = (data[4] & 8U) != 0U;
  frame.len = data[5];  // deliberately unchecked: the decoders must reject bogus lengths
  const std::size_t payload = size - 6 < sizeof frame.data ? size - 6 : sizeof frame.data;
  std::memcpy(frame.data, data + 6, payload);
  check_messages<float>(frame);
  check_messages<double>(frame);
  return 0;
}
