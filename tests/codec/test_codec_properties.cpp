// Property tests over every start bit and length (1..64), both byte orders, CAN (8 bytes) and
// CAN FD (64 bytes), against an independent bit-at-a-time reference that walks the DBC
// sawtooth literally (Motorola: after bit 0 of a byte continue at bit 7 of the next one).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "sideslip/hal/signal_codec.hpp"

namespace hal = sideslip::hal;

namespace {

// splitmix64: deterministic pseudo-random test data.
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
};

bool get_bit(const std::uint8_t* d, unsigned pos) {
  return ((static_cast<unsigned>(d[pos / 8U]) >> (pos % 8U)) & 1U) != 0U;
}
void set_bit(std::uint8_t* d, unsigned pos, bool v) {
  const auto m = static_cast<std::uint8_t>(1U << (pos % 8U));
  d[pos / 8U] = static_cast<std::uint8_t>(v ? (d[pos / 8U] | m) : (d[pos / 8U] & ~m));
}

// Bit positions of the field, from its LSB (index 0) to its MSB; false if it leaves the payload.
bool reference_positions(hal::SignalLayout l, unsigned payload_bytes, unsigned* pos) {
  const unsigned total = payload_bytes * 8U;
  if (l.byte_order == hal::ByteOrder::kLittleEndian) {
    for (unsigned k = 0; k < l.length; ++k) {
      pos[k] = l.start_bit + k;
      if (pos[k] >= total) return false;
    }
    return true;
  }
  unsigned p = l.start_bit;  // MSB
  for (unsigned k = 0; k < l.length; ++k) {
    if (p >= total) return false;
    pos[l.length - 1U - k] = p;
    if (k + 1U < l.length) {
      if (p % 8U == 0U) {
        p += 15U;
      } else {
        p -= 1U;
      }
    }
  }
  return true;
}

std::uint64_t mask(unsigned len) {
  return len == 64U ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1U;
}

void sweep(hal::ByteOrder order, unsigned payload_bytes) {
  Rng rng{0x5EED0000U + payload_bytes + static_cast<unsigned>(order)};
  unsigned fitting = 0;
  unsigned positions[64];
  for (unsigned start = 0; start < payload_bytes * 8U; ++start) {
    for (unsigned len = 1; len <= 64U; ++len) {
      const hal::SignalLayout l{static_cast<std::uint16_t>(start), static_cast<std::uint8_t>(len),
                                order, false};
      const bool fits = reference_positions(l, payload_bytes, positions);
      ASSERT_EQ(hal::layout_fits(l, payload_bytes), fits) << start << "|" << len;
      std::uint8_t background[hal::kCanFdMaxPayload];
      for (unsigned i = 0; i < payload_bytes; ++i)
        background[i] = static_cast<std::uint8_t>(rng.next());
      std::uint8_t d[hal::kCanFdMaxPayload];
      std::memcpy(d, background, payload_bytes);
      const std::uint64_t value = rng.next() & mask(len);
      if (!fits) {
        std::uint64_t raw = 0;
        EXPECT_FALSE(hal::extract_raw(d, payload_bytes, l, &raw));
        EXPECT_FALSE(hal::insert_raw(d, payload_bytes, l, value));
        EXPECT_EQ(std::memcmp(d, background, payload_bytes), 0);
        continue;
      }
      ++fitting;
      // Extract from random data equals the reference read.
      std::uint64_t expect = 0;
      for (unsigned k = 0; k < len; ++k) {
        if (get_bit(background, positions[k])) expect |= std::uint64_t{1} << k;
      }
      std::uint64_t raw = 0;
      ASSERT_TRUE(hal::extract_raw(background, payload_bytes, l, &raw));
      ASSERT_EQ(raw, expect) << start << "|" << len;
      // Insert writes exactly the reference positions and nothing else.
      ASSERT_TRUE(hal::insert_raw(d, payload_bytes, l, value | (~mask(len) & rng.next())));
      std::uint8_t ref[hal::kCanFdMaxPayload];
      std::memcpy(ref, background, payload_bytes);
      for (unsigned k = 0; k < len; ++k) set_bit(ref, positions[k], ((value >> k) & 1U) != 0U);
      ASSERT_EQ(std::memcmp(d, ref, payload_bytes), 0) << start << "|" << len;
      ASSERT_TRUE(hal::extract_raw(d, payload_bytes, l, &raw));
      ASSERT_EQ(raw, value);
    }
  }
  // Every (start, length) combination that fits was exercised: Intel has sum over starts of
  // min(64, bits - start) fits; Motorola the same count by symmetry of the sawtooth.
  unsigned expected_fits = 0;
  for (unsigned start = 0; start < payload_bytes * 8U; ++start) {
    const unsigned room = payload_bytes * 8U - start;
    expected_fits += room < 64U ? room : 64U;
  }
  EXPECT_EQ(fitting, expected_fits);
}

TEST(CodecProperties, IntelCan) {
  sweep(hal::ByteOrder::kLittleEndian, 8);
}
TEST(CodecProperties, MotorolaCan) {
  sweep(hal::ByteOrder::kBigEndian, 8);
}
TEST(CodecProperties, IntelCanFd) {
  sweep(hal::ByteOrder::kLittleEndian, 64);
}
TEST(CodecProperties, MotorolaCanFd) {
  sweep(hal::ByteOrder::kBigEndian, 64);
}

// Physical round trip over every start bit and length, both byte orders, CAN and CAN FD
// payloads: raw -> decode -> encode -> same raw, for scaled signed/unsigned signals.
template <typename Scalar>
void physical_round_trip(double factor, double offset, unsigned max_len) {
  Rng rng{0xC0DEC0DEU};
  unsigned checked = 0;
  for (const unsigned payload : {8U, 64U}) {
    for (const hal::ByteOrder order : {hal::ByteOrder::kLittleEndian, hal::ByteOrder::kBigEndian}) {
      for (const bool is_signed : {false, true}) {
        for (unsigned len = 1; len <= max_len; ++len) {
          for (unsigned start = 0; start < payload * 8U; ++start) {
            const hal::SignalLayout l{static_cast<std::uint16_t>(start),
                                      static_cast<std::uint8_t>(len), order, is_signed};
            if (!hal::layout_fits(l, payload)) continue;
            const hal::SignalDescriptor d =
                hal::make_signal("P", l, factor, offset, 0.0, 0.0, false, 0);
            for (int trial = 0; trial < 2; ++trial) {
              const std::uint64_t bits = rng.next() & mask(len);
              std::uint8_t in[hal::kCanFdMaxPayload] = {};
              ASSERT_TRUE(hal::insert_raw(in, payload, l, bits));
              Scalar v{};
              ASSERT_EQ(hal::decode_signal(d, in, payload, &v), hal::SignalStatus::kOk);
              std::uint8_t out[hal::kCanFdMaxPayload] = {};
              ASSERT_EQ(hal::encode_signal(d, v, hal::SignalStatus::kOk, out, payload),
                        hal::SignalStatus::kOk)
                  << len << " " << start << " " << v;
              ASSERT_EQ(std::memcmp(in, out, payload), 0)
                  << "len " << len << " start " << start << " signed " << is_signed;
              ++checked;
            }
          }
        }
      }
    }
  }
  // Every layout that fits, twice: for max_len 16 that is 2 orders x 2 signs x 2 trials x
  // (fits in 8 bytes + fits in 64 bytes) > 8 * 16 * 500.
  EXPECT_GT(checked, 8U * max_len * 500U);
}

TEST(CodecProperties, PhysicalRoundTripDouble) {
  physical_round_trip<double>(0.01, -40.0, 32);
  physical_round_trip<double>(-0.25, 3.0, 52);  // binary fractions: exact up to 52 bits
  physical_round_trip<double>(1.0, 0.0, 53);
}

TEST(CodecProperties, PhysicalRoundTripFloat) {
  physical_round_trip<float>(0.01, 0.0, 16);
  physical_round_trip<float>(0.5, 0.0, 23);
}

// 64-bit fields: integer path covers the whole range.
TEST(CodecProperties, SixtyFourBitIntegers) {
  const hal::SignalDescriptor u = hal::make_signal(
      "U", {0, 64, hal::ByteOrder::kLittleEndian, false}, 1.0, 0.0, 0.0, 0.0, false, 0);
  const hal::SignalDescriptor s = hal::make_signal("S", {7, 64, hal::ByteOrder::kBigEndian, true},
                                                   1.0, 0.0, 0.0, 0.0, false, 0);
  Rng rng{42};
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = rng.next();
    std::uint8_t d[8] = {};
    ASSERT_EQ(hal::encode_integer(u, x, hal::SignalStatus::kOk, d, 8), hal::SignalStatus::kOk);
    std::uint64_t y = 0;
    ASSERT_EQ(hal::decode_integer(u, d, 8, &y), hal::SignalStatus::kOk);
    ASSERT_EQ(y, x);
    const auto sx = static_cast<std::int64_t>(x);
    ASSERT_EQ(hal::encode_integer(s, sx, hal::SignalStatus::kOk, d, 8), hal::SignalStatus::kOk);
    std::int64_t sy = 0;
    ASSERT_EQ(hal::decode_integer(s, d, 8, &sy), hal::SignalStatus::kOk);
    ASSERT_EQ(sy, sx);
    ASSERT_EQ(d[0], static_cast<std::uint8_t>(x >> 56U));  // Motorola: MSB first
  }
  // Saturation at the top of a 64-bit unsigned scaled field.
  std::uint8_t d[8] = {};
  EXPECT_EQ(hal::encode_signal(u, 1e30, hal::SignalStatus::kOk, d, 8),
            hal::SignalStatus::kSaturated);
  for (const std::uint8_t b : d) EXPECT_EQ(b, 0xFF);
}

}  // namespace
