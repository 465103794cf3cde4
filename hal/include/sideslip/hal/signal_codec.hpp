// Signal codec: raw bit fields of CAN / CAN FD payloads <-> physical values, in DBC conventions.
//
// Bit numbering (as in a DBC file): bit n is bit (n % 8) of byte (n / 8), bit 0 = LSB of a byte.
//  - Intel (@1, little endian): start bit = the signal's LSB; bits go up (n, n+1, ...) and the
//    next byte holds the more significant bits.
//  - Motorola (@0, big endian): start bit = the signal's MSB; bits go down inside a byte, and
//    after bit 0 of byte k continue at bit 7 of byte k+1 (the DBC "sawtooth").
// physical = raw * factor + offset. Encoding inverts this, rounds to nearest (ties away from
// zero) with +,-,*,/ and integer casts only (no libm), so every target gets the same bits.
//
// Ranges: the DBC [min|max] is checked in the raw domain (bounds converted once, at compile time
// for constexpr descriptors), so edge values such as 327.67 with factor 0.01 are not lost to
// binary rounding. A range applies only when min < max (DBC files write [0|0] for "none").
// The reserved invalid value (e.g. all ones / 0x8000) is given as the decoded raw integer.
//
// Everything here is header-only, heap-free and exception-free (used on the ECU).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "sideslip/hal/can_frame.hpp"

namespace sideslip::hal {

// The generated message code calls the codec with constexpr descriptors: inlined, a signal's
// layout, range and scaling fold into a few byte operations and compares. GCC's size heuristics
// otherwise keep one generic out-of-line copy per function (several hundred instructions per
// cycle on a Cortex-M4). Behaviour is the same either way; only the generic chunk loops (fields
// wider than a 32-bit window) stay ordinary functions.
#if defined(__GNUC__) || defined(__clang__)
#define SIDESLIP_CODEC_INLINE __attribute__((always_inline))
#else
#define SIDESLIP_CODEC_INLINE
#endif

enum class ByteOrder : std::uint8_t {
  kLittleEndian = 0,  // Intel, DBC "@1"
  kBigEndian = 1,     // Motorola, DBC "@0"
};

struct SignalLayout {
  std::uint16_t start_bit{0};  // DBC start bit (Intel: LSB, Motorola: MSB)
  std::uint8_t length{1};      // bits, 1..64
  ByteOrder byte_order{ByteOrder::kLittleEndian};
  bool is_signed{false};  // two's complement
};

// Per-signal result, used for both directions.
enum class SignalStatus : std::uint8_t {
  kOk = 0,
  kInvalid,         // decode: the reserved invalid raw value was received (value is meaningless).
                    // encode: request to transmit the invalid value.
  kOutOfRange,      // decode: raw value outside the DBC range (physical value still returned)
  kSaturated,       // encode: value clamped to the DBC / raw range (or off the invalid value)
  kNotFinite,       // encode: NaN or infinity rejected, nothing written
  kLayoutError,     // the field does not fit the payload (or length is 0 or > 64)
  kNoInvalidValue,  // encode: kInvalid requested but the signal has no invalid value
};

// Where a field sits in a frame's payload, derived once by make_signal(). The generated codec's
// constexpr descriptors let the compiler fold layout_fits() and window32() away; a descriptor built
// at run time (an input map, tools/host/input_map.cpp) would redo them for every frame without it
// (decode_frame_signal() below). Only make_signal() sets it: a descriptor filled in by hand keeps
// needed_bytes 0xFF, which the decode_frame_*() functions take as a layout error.
struct FrameWindow {
  std::uint8_t needed_bytes{0xFFU};  // payload bytes the field needs; 0xFF: the layout is invalid
  std::uint8_t first_byte{0};        // word32: the first of the 4 bytes read
  std::uint8_t shift{0};             // word32: right shift of that 32-bit word to the field's LSB
  bool word32{false};  // the field lies in the 4 bytes from first_byte, all inside CanFrame::data
};

// Constant description of one signal; built with make_signal() so the raw range is derived once.
struct SignalDescriptor {
  const char* name{""};
  SignalLayout layout{};
  double factor{1.0};
  double offset{0.0};
  double minimum{0.0};  // physical, as in the DBC
  double maximum{0.0};
  bool has_invalid{false};
  std::int64_t invalid_raw{0};  // decoded raw integer (sign-extended if the signal is signed)
  // Derived: raw range as order-preserving keys (see raw_key()), and the invalid bit pattern.
  std::uint64_t key_min{0};
  std::uint64_t key_max{0};
  std::uint64_t invalid_bits{0};
  float factor_f{1.0F};  // factor/offset rounded to float once (no double math on an M4F)
  float offset_f{0.0F};
  FrameWindow window{};
};

// The descriptor's factor / offset in the Scalar the caller computes in.
template <typename Scalar>
constexpr Scalar factor_as(const SignalDescriptor& d) {
  if constexpr (std::is_same<Scalar, float>::value) {
    return d.factor_f;
  } else {
    return static_cast<Scalar>(d.factor);
  }
}
template <typename Scalar>
constexpr Scalar offset_as(const SignalDescriptor& d) {
  if constexpr (std::is_same<Scalar, float>::value) {
    return d.offset_f;
  } else {
    return static_cast<Scalar>(d.offset);
  }
}

namespace codec_detail {

constexpr std::uint64_t kSignBit = std::uint64_t{1} << 63U;

SIDESLIP_CODEC_INLINE constexpr std::uint64_t low_mask(unsigned bits) {
  return bits >= 64U ? ~std::uint64_t{0} : ((std::uint64_t{1} << bits) - 1U);
}

// DBC Motorola start bit (MSB, sawtooth numbering) -> position counted from the MSB of byte 0.
SIDESLIP_CODEC_INLINE constexpr unsigned motorola_linear(unsigned start_bit) {
  return (start_bit / 8U) * 8U + (7U - (start_bit % 8U));
}

// 2^n as Scalar (exact: powers of two are representable; n <= 64). Built from 32-bit
// conversions so a Cortex-M4F needs no 64-bit int->float library call.
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr Scalar pow2(unsigned n) {
  const Scalar two32 = static_cast<Scalar>(65536U) * static_cast<Scalar>(65536U);
  if (n >= 64U) return two32 * two32;
  if (n >= 32U) return static_cast<Scalar>(std::uint32_t{1} << (n - 32U)) * two32;
  return static_cast<Scalar>(std::uint32_t{1} << n);
}

}  // namespace codec_detail

// True if the field lies inside a payload of payload_bytes bytes.
SIDESLIP_CODEC_INLINE constexpr bool layout_fits(const SignalLayout& layout,
                                                 std::size_t payload_bytes) {
  if (layout.length == 0U || layout.length > 64U) return false;
  const std::size_t total_bits = payload_bytes * 8U;
  if (layout.byte_order == ByteOrder::kLittleEndian) {
    return static_cast<std::size_t>(layout.start_bit) + layout.length <= total_bits;
  }
  return static_cast<std::size_t>(codec_detail::motorola_linear(layout.start_bit)) +
             layout.length <=
         total_bits;
}

namespace codec_detail {

// Bit-chunk loops over any field up to 64 bits: the general path of extract_raw() /
// insert_raw(), and the reference the tests compare the 32-bit window path with.
constexpr bool extract_raw_chunked(const std::uint8_t* data, std::size_t len,
                                   const SignalLayout& layout, std::uint64_t* raw) {
  if (data == nullptr || raw == nullptr || !::sideslip::hal::layout_fits(layout, len)) return false;
  std::uint64_t value = 0U;
  unsigned remaining = layout.length;
  if (layout.byte_order == ByteOrder::kLittleEndian) {
    unsigned pos = layout.start_bit;
    unsigned shift = 0U;
    while (remaining > 0U) {
      const unsigned bit = pos % 8U;
      const unsigned n = (8U - bit) < remaining ? (8U - bit) : remaining;
      const std::uint64_t chunk =
          (static_cast<std::uint64_t>(data[pos / 8U]) >> bit) & codec_detail::low_mask(n);
      value |= chunk << shift;
      shift += n;
      pos += n;
      remaining -= n;
    }
  } else {
    unsigned lin = codec_detail::motorola_linear(layout.start_bit);
    while (remaining > 0U) {
      const unsigned avail = 8U - (lin % 8U);  // bits left in this byte, counted from its MSB side
      const unsigned n = avail < remaining ? avail : remaining;
      const std::uint64_t chunk =
          (static_cast<std::uint64_t>(data[lin / 8U]) >> (avail - n)) & codec_detail::low_mask(n);
      value = (n >= 64U ? 0U : (value << n)) | chunk;
      lin += n;
      remaining -= n;
    }
  }
  *raw = value;
  return true;
}

constexpr bool insert_raw_chunked(std::uint8_t* data, std::size_t len, const SignalLayout& layout,
                                  std::uint64_t raw) {
  if (data == nullptr || !::sideslip::hal::layout_fits(layout, len)) return false;
  unsigned remaining = layout.length;
  if (layout.byte_order == ByteOrder::kLittleEndian) {
    unsigned pos = layout.start_bit;
    unsigned shift = 0U;
    while (remaining > 0U) {
      const unsigned bit = pos % 8U;
      const unsigned n = (8U - bit) < remaining ? (8U - bit) : remaining;
      const std::uint64_t mask = codec_detail::low_mask(n) << bit;
      const std::uint64_t chunk = ((raw >> shift) & codec_detail::low_mask(n)) << bit;
      std::uint8_t& byte = data[pos / 8U];
      byte = static_cast<std::uint8_t>((byte & ~mask) | chunk);
      shift += n;
      pos += n;
      remaining -= n;
    }
  } else {
    unsigned lin = codec_detail::motorola_linear(layout.start_bit);
    while (remaining > 0U) {
      const unsigned avail = 8U - (lin % 8U);
      const unsigned n = avail < remaining ? avail : remaining;
      remaining -= n;  // bits of raw below this chunk
      const unsigned shift = avail - n;
      const std::uint64_t mask = codec_detail::low_mask(n) << shift;
      const std::uint64_t chunk = ((raw >> remaining) & codec_detail::low_mask(n)) << shift;
      std::uint8_t& byte = data[lin / 8U];
      byte = static_cast<std::uint8_t>((byte & ~mask) | chunk);
      lin += n;
    }
  }
  return true;
}

SIDESLIP_CODEC_INLINE constexpr std::uint32_t low_mask32(unsigned bits) {
  return bits >= 32U ? ~std::uint32_t{0} : ((std::uint32_t{1} << bits) - 1U);
}

// A field that lies inside 4 consecutive bytes (offset in its first byte + length <= 32: every
// field up to 25 bits, and byte-aligned ones up to 32) is read and written as one 32-bit word
// of those bytes: no 64-bit shifts, which a Cortex-M4 does in several instructions each.
struct Window32 {
  unsigned first_byte{0};
  unsigned bytes{0};  // 1..4, all inside the payload when the layout fits
  unsigned shift{0};  // right shift of the assembled word to the field's LSB
};

SIDESLIP_CODEC_INLINE constexpr bool window32(const SignalLayout& layout, Window32* w) {
  const unsigned lin = layout.byte_order == ByteOrder::kLittleEndian
                           ? layout.start_bit
                           : motorola_linear(layout.start_bit);
  const unsigned offset = lin % 8U;  // Intel: from the byte's LSB; Motorola: from its MSB
  if (offset + layout.length > 32U) return false;
  w->first_byte = lin / 8U;
  w->bytes = (offset + layout.length + 7U) / 8U;
  w->shift = layout.byte_order == ByteOrder::kLittleEndian ? offset
                                                           : w->bytes * 8U - offset - layout.length;
  return true;
}

// Intel: bytes little-endian (first byte = least significant); Motorola: big-endian.
SIDESLIP_CODEC_INLINE constexpr std::uint32_t load_window(const std::uint8_t* data,
                                                          const Window32& w, ByteOrder order) {
  std::uint32_t word = 0U;
  for (unsigned k = 0; k < w.bytes; ++k) {
    const std::uint32_t b = data[w.first_byte + k];
    word = order == ByteOrder::kLittleEndian ? (word | (b << (8U * k))) : ((word << 8U) | b);
  }
  return word;
}

SIDESLIP_CODEC_INLINE constexpr void store_window(std::uint8_t* data, const Window32& w,
                                                  ByteOrder order, std::uint32_t word) {
  for (unsigned k = 0; k < w.bytes; ++k) {
    const unsigned byte_shift =
        order == ByteOrder::kLittleEndian ? 8U * k : 8U * (w.bytes - 1U - k);
    data[w.first_byte + k] = static_cast<std::uint8_t>(word >> byte_shift);
  }
}

}  // namespace codec_detail

// Reads the field's raw bits (zero-extended). Returns false if it does not fit.
SIDESLIP_CODEC_INLINE constexpr bool extract_raw(const std::uint8_t* data, std::size_t len,
                                                 const SignalLayout& layout, std::uint64_t* raw) {
  if (data == nullptr || raw == nullptr || !layout_fits(layout, len)) return false;
  codec_detail::Window32 w{};
  if (!codec_detail::window32(layout, &w)) {
    return codec_detail::extract_raw_chunked(data, len, layout, raw);
  }
  *raw = (codec_detail::load_window(data, w, layout.byte_order) >> w.shift) &
         codec_detail::low_mask32(layout.length);
  return true;
}

// Writes the low `length` bits of raw into the field, leaving all other bits untouched.
SIDESLIP_CODEC_INLINE constexpr bool insert_raw(std::uint8_t* data, std::size_t len,
                                                const SignalLayout& layout, std::uint64_t raw) {
  if (data == nullptr || !layout_fits(layout, len)) return false;
  codec_detail::Window32 w{};
  if (!codec_detail::window32(layout, &w)) {
    return codec_detail::insert_raw_chunked(data, len, layout, raw);
  }
  const std::uint32_t mask = codec_detail::low_mask32(layout.length) << w.shift;
  const std::uint32_t field = (static_cast<std::uint32_t>(raw) << w.shift) & mask;
  const std::uint32_t word = codec_detail::load_window(data, w, layout.byte_order);
  codec_detail::store_window(data, w, layout.byte_order, (word & ~mask) | field);
  return true;
}

// Two's-complement sign extension of a `length`-bit value (1..64).
SIDESLIP_CODEC_INLINE constexpr std::int64_t sign_extend(std::uint64_t raw, unsigned length) {
  if (length == 0U || length >= 64U) return static_cast<std::int64_t>(raw);
  const std::uint64_t sign = std::uint64_t{1} << (length - 1U);
  raw &= codec_detail::low_mask(length);
  if ((raw & sign) != 0U) raw |= ~codec_detail::low_mask(length);
  return static_cast<std::int64_t>(raw);  // modular conversion (well defined since C++20, and
                                          // two's complement on every target we build for)
}

// Order-preserving unsigned key of a raw field: unsigned raw as is, signed raw biased by 2^63.
SIDESLIP_CODEC_INLINE constexpr std::uint64_t raw_key(std::uint64_t raw_bits,
                                                      const SignalLayout& layout) {
  if (!layout.is_signed) return raw_bits & codec_detail::low_mask(layout.length);
  return static_cast<std::uint64_t>(sign_extend(raw_bits, layout.length)) ^ codec_detail::kSignBit;
}

// Inverse of raw_key(): the field's bit pattern.
SIDESLIP_CODEC_INLINE constexpr std::uint64_t key_to_bits(std::uint64_t key,
                                                          const SignalLayout& layout) {
  const std::uint64_t v = layout.is_signed ? (key ^ codec_detail::kSignBit) : key;
  return v & codec_detail::low_mask(layout.length);
}

// Smallest and largest key the field can hold.
SIDESLIP_CODEC_INLINE constexpr std::uint64_t key_lowest(const SignalLayout& layout) {
  if (!layout.is_signed) return 0U;
  return codec_detail::kSignBit - (std::uint64_t{1} << (layout.length - 1U));
}
SIDESLIP_CODEC_INLINE constexpr std::uint64_t key_highest(const SignalLayout& layout) {
  if (!layout.is_signed) return codec_detail::low_mask(layout.length);
  return codec_detail::kSignBit + (std::uint64_t{1} << (layout.length - 1U)) - 1U;
}

// Round to nearest integer, ties away from zero, without libm (constexpr, deterministic).
// NaN and values already beyond the mantissa's integer range are returned unchanged.
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr Scalar round_half_away(Scalar x) {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be floating point");
  const Scalar integral_limit = codec_detail::pow2<Scalar>(std::numeric_limits<Scalar>::digits);
  const bool negative = x < Scalar(0);
  const Scalar ax = negative ? -x : x;
  if (!(ax < integral_limit)) return x;  // integral already, infinite or NaN
  // Truncation, exact here; 32-bit when it fits (always for float).
  const Scalar whole_s = ax < codec_detail::pow2<Scalar>(31U)
                             ? static_cast<Scalar>(static_cast<std::int32_t>(ax))
                             : static_cast<Scalar>(static_cast<std::int64_t>(ax));
  const Scalar rounded = (ax - whole_s >= Scalar(0.5)) ? whole_s + Scalar(1) : whole_s;
  return negative ? -rounded : rounded;
}

// Scalar value (already integral) -> key, saturating to the field's representable range.
// *clamped is set when the value was outside it.
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr std::uint64_t scalar_to_key(Scalar r, const SignalLayout& layout,
                                                            bool* clamped) {
  const unsigned len = layout.length;
  if (layout.is_signed) {
    const Scalar half = codec_detail::pow2<Scalar>(len - 1U);
    if (r >= half) {
      *clamped = true;
      return key_highest(layout);
    }
    if (r < -half) {
      *clamped = true;
      return key_lowest(layout);
    }
    const std::int64_t v =
        (r < codec_detail::pow2<Scalar>(31U) && r >= -codec_detail::pow2<Scalar>(31U))
            ? static_cast<std::int64_t>(static_cast<std::int32_t>(r))
            : static_cast<std::int64_t>(r);
    return static_cast<std::uint64_t>(v) ^ codec_detail::kSignBit;
  }
  if (r < Scalar(0)) {
    *clamped = true;
    return 0U;
  }
  if (r >= codec_detail::pow2<Scalar>(len)) {
    *clamped = true;
    return key_highest(layout);
  }
  if (r < codec_detail::pow2<Scalar>(32U)) return static_cast<std::uint32_t>(r);
  return static_cast<std::uint64_t>(r);
}

// The field's FrameWindow (needed_bytes 0xFF for a length of 0 or over 64 bits).
constexpr FrameWindow frame_window(const SignalLayout& layout) {
  FrameWindow w{};
  if (layout.length == 0U || layout.length > 64U) return w;
  const unsigned lin = layout.byte_order == ByteOrder::kLittleEndian
                           ? layout.start_bit
                           : codec_detail::motorola_linear(layout.start_bit);
  const unsigned end_bytes = (lin + layout.length + 7U) / 8U;  // as layout_fits() counts
  if (end_bytes > kCanFdMaxPayload) return w;                  // fits no payload
  w.needed_bytes = static_cast<std::uint8_t>(end_bytes);
  const unsigned offset = lin % 8U;  // Intel: from the byte's LSB; Motorola: from its MSB
  const unsigned first = lin / 8U;
  if (offset + layout.length <= 32U && first + 4U <= kCanFdMaxPayload) {
    w.word32 = true;
    w.first_byte = static_cast<std::uint8_t>(first);
    w.shift = static_cast<std::uint8_t>(
        layout.byte_order == ByteOrder::kLittleEndian ? offset : 32U - offset - layout.length);
  }
  return w;
}

// Builds a descriptor, deriving the raw range from the physical DBC range once.
constexpr SignalDescriptor make_signal(const char* name, SignalLayout layout, double factor,
                                       double offset, double minimum, double maximum,
                                       bool has_invalid, std::int64_t invalid_raw) {
  SignalDescriptor d{};
  d.name = name;
  d.layout = layout;
  d.factor = factor;
  d.offset = offset;
  d.minimum = minimum;
  d.maximum = maximum;
  d.has_invalid = has_invalid;
  d.invalid_raw = invalid_raw;
  d.factor_f = static_cast<float>(factor);
  d.offset_f = static_cast<float>(offset);
  if (layout.length == 0U || layout.length > 64U) return d;  // layout_fits() rejects it later
  d.window = frame_window(layout);
  d.key_min = key_lowest(layout);
  d.key_max = key_highest(layout);
  d.invalid_bits = static_cast<std::uint64_t>(invalid_raw) & codec_detail::low_mask(layout.length);
  if (minimum < maximum && factor != 0.0) {
    double lo = round_half_away((minimum - offset) / factor);
    double hi = round_half_away((maximum - offset) / factor);
    if (factor < 0.0) {
      const double t = lo;
      lo = hi;
      hi = t;
    }
    bool ignored = false;
    d.key_min = scalar_to_key(lo, layout, &ignored);
    d.key_max = scalar_to_key(hi, layout, &ignored);
  }
  return d;
}

// Status of a received raw field: invalid value first, then the range.
SIDESLIP_CODEC_INLINE constexpr SignalStatus classify_raw(const SignalDescriptor& d,
                                                          std::uint64_t raw_bits) {
  if (d.has_invalid && raw_bits == d.invalid_bits) return SignalStatus::kInvalid;
  const std::uint64_t key = raw_key(raw_bits, d.layout);
  if (key < d.key_min || key > d.key_max) return SignalStatus::kOutOfRange;
  return SignalStatus::kOk;
}

namespace codec_detail {

// The physical value (bus units) and status of a field's raw bits: the second half of
// decode_signal() and decode_frame_signal().
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr SignalStatus physical_from_bits(const SignalDescriptor& d,
                                                                std::uint64_t bits, Scalar* value) {
  // Fields up to 32 bits convert through 32-bit integers: same value, and a single VCVT on a
  // Cortex-M4F instead of a 64-bit library call.
  Scalar raw{};
  if (d.layout.length <= 32U) {
    raw = d.layout.is_signed
              ? static_cast<Scalar>(static_cast<std::int32_t>(sign_extend(bits, d.layout.length)))
              : static_cast<Scalar>(static_cast<std::uint32_t>(bits));
  } else {
    raw = d.layout.is_signed ? static_cast<Scalar>(sign_extend(bits, d.layout.length))
                             : static_cast<Scalar>(bits);
  }
  *value = raw * factor_as<Scalar>(d) + offset_as<Scalar>(d);
  return classify_raw(d, bits);
}

// The integer and status of a field's raw bits: the second half of decode_integer() and
// decode_frame_integer().
template <typename T>
SIDESLIP_CODEC_INLINE constexpr SignalStatus integer_from_bits(const SignalDescriptor& d,
                                                               std::uint64_t bits, T* value) {
  if (d.layout.is_signed) {
    *value = static_cast<T>(sign_extend(bits, d.layout.length));
  } else {
    *value = static_cast<T>(bits);
  }
  return classify_raw(d, bits);
}

// The field's raw bits read through its FrameWindow: what extract_raw() gives for the frame's
// payload, and false where extract_raw() is false. A word32 field reads the 4 bytes from
// first_byte, also past len: the bytes outside the field are shifted or masked away.
SIDESLIP_CODEC_INLINE constexpr bool frame_raw(const SignalDescriptor& d, const CanFrame& f,
                                               std::uint64_t* bits) {
  const FrameWindow& w = d.window;
  // needed_bytes 0xFF (an invalid layout) exceeds every valid length; a len beyond CanFrame::data
  // (no real frame has one) is refused rather than read past the array.
  if (f.len > kCanFdMaxPayload || f.len < w.needed_bytes) return false;
  if (!w.word32) return extract_raw(f.data, f.len, d.layout, bits);
  const std::uint8_t* p = f.data + w.first_byte;
  const std::uint32_t b0 = p[0];
  const std::uint32_t b1 = p[1];
  const std::uint32_t b2 = p[2];
  const std::uint32_t b3 = p[3];
  const std::uint32_t word = d.layout.byte_order == ByteOrder::kLittleEndian
                                 ? (b0 | (b1 << 8U) | (b2 << 16U) | (b3 << 24U))
                                 : ((b0 << 24U) | (b1 << 16U) | (b2 << 8U) | b3);
  *bits = (word >> w.shift) & low_mask32(d.layout.length);
  return true;
}

}  // namespace codec_detail

// Decodes one signal to its physical value (bus units). *value is written unless kLayoutError.
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr SignalStatus decode_signal(const SignalDescriptor& d,
                                                           const std::uint8_t* data,
                                                           std::size_t len, Scalar* value) {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be floating point");
  std::uint64_t bits = 0U;
  if (value == nullptr || !extract_raw(data, len, d.layout, &bits)) {
    return SignalStatus::kLayoutError;
  }
  return codec_detail::physical_from_bits(d, bits, value);
}

// Decodes an integer-valued signal (factor 1, offset 0: counters, CRCs, flags, enums) into T.
// The caller (generated code) picks a T wide enough for the field.
template <typename T>
SIDESLIP_CODEC_INLINE constexpr SignalStatus decode_integer(const SignalDescriptor& d,
                                                            const std::uint8_t* data,
                                                            std::size_t len, T* value) {
  static_assert(std::is_integral<T>::value, "T must be an integer type");
  std::uint64_t bits = 0U;
  if (value == nullptr || !extract_raw(data, len, d.layout, &bits)) {
    return SignalStatus::kLayoutError;
  }
  return codec_detail::integer_from_bits(d, bits, value);
}

// decode_signal() of a frame's payload through the descriptor's FrameWindow: the same status and
// value for every frame with len <= 64 (tests/codec/test_codec_window.cpp), without recomputing
// the layout per frame. For descriptors built by make_signal() at run time (firmware/car_bus.hpp);
// the generated codec folds its own.
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr SignalStatus decode_frame_signal(const SignalDescriptor& d,
                                                                 const CanFrame& f, Scalar* value) {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be floating point");
  std::uint64_t bits = 0U;
  if (value == nullptr || !codec_detail::frame_raw(d, f, &bits)) return SignalStatus::kLayoutError;
  return codec_detail::physical_from_bits(d, bits, value);
}

// decode_integer() of a frame's payload through the descriptor's FrameWindow.
template <typename T>
SIDESLIP_CODEC_INLINE constexpr SignalStatus decode_frame_integer(const SignalDescriptor& d,
                                                                  const CanFrame& f, T* value) {
  static_assert(std::is_integral<T>::value, "T must be an integer type");
  std::uint64_t bits = 0U;
  if (value == nullptr || !codec_detail::frame_raw(d, f, &bits)) return SignalStatus::kLayoutError;
  return codec_detail::integer_from_bits(d, bits, value);
}

namespace codec_detail {

// Clamps a key into the descriptor's range and off the invalid value; writes the field.
SIDESLIP_CODEC_INLINE constexpr SignalStatus write_key(const SignalDescriptor& d, std::uint64_t key,
                                                       bool clamped, std::uint8_t* data,
                                                       std::size_t len) {
  if (key < d.key_min) {
    key = d.key_min;
    clamped = true;
  }
  if (key > d.key_max) {
    key = d.key_max;
    clamped = true;
  }
  if (d.has_invalid && key_to_bits(key, d.layout) == d.invalid_bits) {
    // A valid value must never go out as the reserved pattern: step one towards the range.
    key = (key > d.key_min) ? key - 1U : key + 1U;
    clamped = true;
  }
  if (!insert_raw(data, len, d.layout, key_to_bits(key, d.layout))) {
    return SignalStatus::kLayoutError;
  }
  return clamped ? SignalStatus::kSaturated : SignalStatus::kOk;
}

SIDESLIP_CODEC_INLINE constexpr SignalStatus write_invalid(const SignalDescriptor& d,
                                                           std::uint8_t* data, std::size_t len) {
  if (!d.has_invalid) return SignalStatus::kNoInvalidValue;
  return insert_raw(data, len, d.layout, d.invalid_bits) ? SignalStatus::kOk
                                                         : SignalStatus::kLayoutError;
}

}  // namespace codec_detail

// Encodes a physical value (bus units). request == kInvalid writes the invalid value instead.
// Result: kOk, kSaturated (written, clamped), kNotFinite / kLayoutError / kNoInvalidValue
// (nothing written).
template <typename Scalar>
SIDESLIP_CODEC_INLINE constexpr SignalStatus encode_signal(const SignalDescriptor& d, Scalar value,
                                                           SignalStatus request, std::uint8_t* data,
                                                           std::size_t len) {
  static_assert(std::is_floating_point<Scalar>::value, "Scalar must be floating point");
  if (!layout_fits(d.layout, len) || data == nullptr) return SignalStatus::kLayoutError;
  if (request == SignalStatus::kInvalid) return codec_detail::write_invalid(d, data, len);
  // NaN fails every comparison, so this one test rejects NaN and both infinities.
  constexpr Scalar kMax = std::numeric_limits<Scalar>::max();
  if (!(value >= -kMax && value <= kMax)) return SignalStatus::kNotFinite;
  const Scalar r = round_half_away((value - offset_as<Scalar>(d)) / factor_as<Scalar>(d));
  if (!(r >= -kMax && r <= kMax)) return SignalStatus::kNotFinite;  // factor 0 or overflow
  bool clamped = false;
  const std::uint64_t key = scalar_to_key(r, d.layout, &clamped);
  return codec_detail::write_key(d, key, clamped, data, len);
}

// Encodes an integer-valued signal (counterpart of decode_integer()).
template <typename T>
SIDESLIP_CODEC_INLINE constexpr SignalStatus encode_integer(const SignalDescriptor& d, T value,
                                                            SignalStatus request,
                                                            std::uint8_t* data, std::size_t len) {
  static_assert(std::is_integral<T>::value, "T must be an integer type");
  if (!layout_fits(d.layout, len) || data == nullptr) return SignalStatus::kLayoutError;
  if (request == SignalStatus::kInvalid) return codec_detail::write_invalid(d, data, len);
  const SignalLayout& l = d.layout;
  bool clamped = false;
  std::uint64_t key = 0U;
  bool negative = false;
  if constexpr (std::is_signed<T>::value) negative = value < static_cast<T>(0);
  if (negative) {
    if (!l.is_signed) {
      clamped = true;
      key = 0U;
    } else {
      key = static_cast<std::uint64_t>(static_cast<std::int64_t>(value)) ^ codec_detail::kSignBit;
      if (key < key_lowest(l)) {
        key = key_lowest(l);
        clamped = true;
      }
    }
  } else {
    const auto v = static_cast<std::uint64_t>(value);
    const std::uint64_t max_magnitude =
        l.is_signed ? (std::uint64_t{1} << (l.length - 1U)) - 1U : codec_detail::low_mask(l.length);
    if (v > max_magnitude) {
      clamped = true;
      key = key_highest(l);
    } else {
      key = l.is_signed ? (v ^ codec_detail::kSignBit) : v;
    }
  }
  return codec_detail::write_key(d, key, clamped, data, len);
}

// ---- Message level (used by the code generated from the DBC) ----

enum class DecodeStatus : std::uint8_t {
  kOk = 0,        // every signal kOk
  kSignalNotOk,   // frame decoded; at least one signal is kInvalid / kOutOfRange (see statuses)
  kWrongId,       // frame ID or ID format (11/29 bit) is not this message's
  kWrongLength,   // fewer payload bytes than the message's DLC, or a length no CAN frame has
  kNotDataFrame,  // remote or error frame
  kNullArgument,
};

enum class EncodeStatus : std::uint8_t {
  kOk = 0,
  kSaturated,  // frame written; at least one value was clamped (see the signal statuses)
  kRejected,   // a value was NaN/infinite or an invalid value was requested for a signal
               // without one; the output frame was left untouched
  kNullArgument,
};

// Checks that `frame` can carry message (id, extended, dlc).
SIDESLIP_CODEC_INLINE constexpr DecodeStatus check_frame(const CanFrame& frame, std::uint32_t id,
                                                         bool extended, std::uint32_t dlc) {
  if (frame.remote || frame.error) return DecodeStatus::kNotDataFrame;
  if (frame.id != id || frame.extended != extended) return DecodeStatus::kWrongId;
  const std::uint8_t max_len = frame.fd ? kCanFdMaxPayload : kCanMaxPayload;
  if (frame.len > max_len || frame.len < dlc) return DecodeStatus::kWrongLength;
  return DecodeStatus::kOk;
}

// Folds one signal's encode status into the message's.
SIDESLIP_CODEC_INLINE constexpr EncodeStatus fold_encode(EncodeStatus message,
                                                         SignalStatus signal) {
  if (message == EncodeStatus::kRejected || signal == SignalStatus::kNotFinite ||
      signal == SignalStatus::kLayoutError || signal == SignalStatus::kNoInvalidValue) {
    return EncodeStatus::kRejected;
  }
  if (signal == SignalStatus::kSaturated) return EncodeStatus::kSaturated;
  return message;
}

}  // namespace sideslip::hal
