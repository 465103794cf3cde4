// Hand-computed vectors for the signal codec (bit layouts worked out on paper from the DBC
// conventions: Intel start = LSB, Motorola start = MSB in sawtooth numbering).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "sideslip/hal/signal_codec.hpp"

namespace hal = sideslip::hal;
using hal::ByteOrder;
using hal::SignalLayout;
using hal::SignalStatus;

namespace {

std::uint64_t extract(const std::uint8_t* data, std::size_t len, SignalLayout l) {
  std::uint64_t raw = 0xDEADBEEFU;
  EXPECT_TRUE(hal::extract_raw(data, len, l, &raw));
  return raw;
}

constexpr SignalLayout intel(std::uint16_t start, std::uint8_t len, bool is_signed = false) {
  return {start, len, ByteOrder::kLittleEndian, is_signed};
}
constexpr SignalLayout motorola(std::uint16_t start, std::uint8_t len, bool is_signed = false) {
  return {start, len, ByteOrder::kBigEndian, is_signed};
}

TEST(SignalCodecVectors, IntelAlignedAndUnaligned) {
  const std::uint8_t d[8] = {0xAB, 0xCD, 0xD2, 0x04, 0, 0, 0, 0};
  EXPECT_EQ(extract(d, 8, intel(16, 16)), 0x04D2U);  // bytes 2 (LSB), 3 (MSB)
  EXPECT_EQ(extract(d, 8, intel(4, 12)), 0xCDAU);    // high nibble of byte 0, then byte 1
  EXPECT_EQ(extract(d, 8, intel(0, 4)), 0xBU);
  EXPECT_EQ(extract(d, 8, intel(9, 1)), 0U);  // 0xCD = 1100 1101: bit 1 is 0
  EXPECT_EQ(extract(d, 8, intel(10, 1)), 1U);
}

TEST(SignalCodecVectors, MotorolaInsideOneByte) {
  const std::uint8_t d[8] = {0x28, 0xA5, 0, 0, 0, 0, 0, 0};  // 0x28 = 0010 1000
  EXPECT_EQ(extract(d, 8, motorola(5, 3)), 5U);              // bits 5,4,3 = 1,0,1
  EXPECT_EQ(extract(d, 8, motorola(7, 8)), 0x28U);
  EXPECT_EQ(extract(d, 8, motorola(11, 4)), 0x5U);  // low nibble of byte 1
  EXPECT_EQ(extract(d, 8, motorola(15, 4)), 0xAU);  // high nibble of byte 1
  EXPECT_EQ(extract(d, 8, motorola(13, 2)), 0x2U);  // 0xA5 = 1010 0101: bits 5,4 = 1,0
}

TEST(SignalCodecVectors, MotorolaAcrossBytes) {
  const std::uint8_t d[8] = {0xAB, 0xCD, 0x12, 0x34, 0, 0, 0, 0};
  EXPECT_EQ(extract(d, 8, motorola(7, 16)), 0xABCDU);   // byte 0 MSB, byte 1 LSB
  EXPECT_EQ(extract(d, 8, motorola(3, 12)), 0xBCDU);    // low nibble of byte 0, then byte 1
  EXPECT_EQ(extract(d, 8, motorola(23, 16)), 0x1234U);  // bytes 2, 3
  EXPECT_EQ(extract(d, 8, motorola(1, 10)), 0x3CDU);    // bits 1,0 of byte 0 = 11, then 0xCD
  EXPECT_EQ(extract(d, 8, motorola(12, 9)), 0x0D1U);    // 0xCD bits 4..0 = 01101, 0x12 top 4 = 0001
}

TEST(SignalCodecVectors, SixtyFourBitSignals) {
  const std::uint8_t d[9] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x80};
  EXPECT_EQ(extract(d, 8, intel(0, 64)), 0x0807060504030201ULL);
  EXPECT_EQ(extract(d, 8, motorola(7, 64)), 0x0102030405060708ULL);
  std::uint8_t fd[hal::kCanFdMaxPayload] = {};
  fd[0] = 0x0A;
  for (int i = 1; i < 8; ++i) fd[i] = static_cast<std::uint8_t>(0x11 * i);
  fd[8] = 0x80;
  // Motorola from bit 3 of byte 0: 4 + 7*8 + 4 bits over 9 bytes (CAN FD only).
  EXPECT_EQ(extract(fd, 12, motorola(3, 64)), 0xA112233445566778ULL);
  std::uint64_t raw = 0;
  EXPECT_FALSE(hal::extract_raw(fd, 8, motorola(3, 64), &raw));
  EXPECT_FALSE(hal::extract_raw(fd, 8, intel(1, 64), &raw));
  EXPECT_EQ(hal::sign_extend(extract(d, 8, motorola(7, 64)), 64), 0x0102030405060708LL);
}

TEST(SignalCodecVectors, InsertLeavesOtherBits) {
  std::uint8_t d[8] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  ASSERT_TRUE(hal::insert_raw(d, 8, motorola(3, 12), 0x000));
  EXPECT_EQ(d[0], 0xF0);
  EXPECT_EQ(d[1], 0x00);
  EXPECT_EQ(d[2], 0xFF);
  ASSERT_TRUE(hal::insert_raw(d, 8, intel(20, 8), 0x5A));  // high nibble of byte 2 = 0xA, low of 3
  EXPECT_EQ(d[2], 0xAF);
  EXPECT_EQ(d[3], 0xF5);
  EXPECT_FALSE(hal::insert_raw(d, 8, intel(60, 8), 1));
  EXPECT_FALSE(hal::insert_raw(d, 8, motorola(7, 0), 1));
}

TEST(SignalCodecVectors, SignExtension) {
  EXPECT_EQ(hal::sign_extend(0x1, 1), -1);
  EXPECT_EQ(hal::sign_extend(0x0, 1), 0);
  EXPECT_EQ(hal::sign_extend(0x7F, 8), 127);
  EXPECT_EQ(hal::sign_extend(0x80, 8), -128);
  EXPECT_EQ(hal::sign_extend(0xFFF, 12), -1);
  EXPECT_EQ(hal::sign_extend(0x800, 12), -2048);
  EXPECT_EQ(hal::sign_extend(0x8000000000000000ULL, 64), std::numeric_limits<std::int64_t>::min());
  for (unsigned len = 1; len <= 64; ++len) {
    const std::uint64_t top = std::uint64_t{1} << (len - 1U);
    const std::uint64_t all = len == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1U;
    EXPECT_EQ(hal::sign_extend(all, len), -1) << len;
    EXPECT_EQ(hal::sign_extend(top - 1U, len), static_cast<std::int64_t>(top - 1U)) << len;
    // -2^(len-1), computed without overflow
    const std::int64_t most_negative =
        len == 64 ? std::numeric_limits<std::int64_t>::min() : -static_cast<std::int64_t>(top);
    EXPECT_EQ(hal::sign_extend(top, len), most_negative) << len;
  }
}

TEST(SignalCodecVectors, RoundHalfAway) {
  EXPECT_EQ(hal::round_half_away(2.5), 3.0);
  EXPECT_EQ(hal::round_half_away(-2.5), -3.0);
  EXPECT_EQ(hal::round_half_away(2.4999), 2.0);
  EXPECT_EQ(hal::round_half_away(0.49999999999999994), 0.0);  // floor(x + 0.5) would give 1
  EXPECT_EQ(hal::round_half_away(-0.5F), -1.0F);
  EXPECT_EQ(hal::round_half_away(1e300), 1e300);
  EXPECT_EQ(hal::round_half_away(8388609.0F), 8388609.0F);
  EXPECT_TRUE(std::isnan(hal::round_half_away(std::numeric_limits<double>::quiet_NaN())));
}

// YawRate of the bus: 16|16@1- (0.01,0) [-327.67|327.67], invalid -32768.
constexpr hal::SignalDescriptor kYaw =
    hal::make_signal("YawRate", intel(16, 16, true), 0.01, 0.0, -327.67, 327.67, true, -32768);

TEST(SignalCodecVectors, DerivedRawRangeIsExactAtTheEdges) {
  static_assert(kYaw.key_min == 0x8000000000000000ULL - 32767U, "raw min -32767");
  static_assert(kYaw.key_max == 0x8000000000000000ULL + 32767U, "raw max 32767");
  static_assert(kYaw.invalid_bits == 0x8000U, "invalid pattern");
  std::uint8_t d[8] = {0, 0, 0xFF, 0x7F, 0, 0, 0, 0};  // raw 32767
  double v = 0;
  EXPECT_EQ(hal::decode_signal(kYaw, d, 8, &v), SignalStatus::kOk);
  EXPECT_DOUBLE_EQ(v, 327.67);
  d[2] = 0x00;
  d[3] = 0x80;  // raw -32768
  EXPECT_EQ(hal::decode_signal(kYaw, d, 8, &v), SignalStatus::kInvalid);
  d[2] = 0x2E;
  d[3] = 0xFB;  // 0xFB2E = -1234
  EXPECT_EQ(hal::decode_signal(kYaw, d, 8, &v), SignalStatus::kOk);
  EXPECT_DOUBLE_EQ(v, -12.34);
  float f = 0;
  EXPECT_EQ(hal::decode_signal(kYaw, d, 8, &f), SignalStatus::kOk);
  EXPECT_FLOAT_EQ(f, -12.34F);
}

TEST(SignalCodecVectors, EncodeRoundsSaturatesAndRejects) {
  std::uint8_t d[8] = {};
  EXPECT_EQ(hal::encode_signal(kYaw, 12.34, SignalStatus::kOk, d, 8), SignalStatus::kOk);
  EXPECT_EQ(d[2], 0xD2);
  EXPECT_EQ(d[3], 0x04);
  EXPECT_EQ(hal::encode_signal(kYaw, 327.67, SignalStatus::kOk, d, 8), SignalStatus::kOk);
  EXPECT_EQ(d[2], 0xFF);
  EXPECT_EQ(d[3], 0x7F);
  EXPECT_EQ(hal::encode_signal(kYaw, 400.0, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[3], 0x7F);
  // Below the range: clamps to -32767 (0x8001), never to the invalid 0x8000.
  EXPECT_EQ(hal::encode_signal(kYaw, -1e9F, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[2], 0x01);
  EXPECT_EQ(d[3], 0x80);
  const std::uint8_t before[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  std::uint8_t e[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  EXPECT_EQ(
      hal::encode_signal(kYaw, std::numeric_limits<double>::quiet_NaN(), SignalStatus::kOk, e, 8),
      SignalStatus::kNotFinite);
  EXPECT_EQ(
      hal::encode_signal(kYaw, std::numeric_limits<float>::infinity(), SignalStatus::kOk, e, 8),
      SignalStatus::kNotFinite);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(e[i], before[i]);
  EXPECT_EQ(hal::encode_signal(kYaw, 0.0, SignalStatus::kInvalid, e, 8), SignalStatus::kOk);
  EXPECT_EQ(e[2], 0x00);
  EXPECT_EQ(e[3], 0x80);
  EXPECT_EQ(e[1], 2);
  EXPECT_EQ(e[4], 5);
  EXPECT_EQ(hal::encode_signal(kYaw, 0.0, SignalStatus::kOk, e, 3), SignalStatus::kLayoutError);
}

TEST(SignalCodecVectors, TiesRoundAwayFromZero) {
  constexpr hal::SignalDescriptor half =
      hal::make_signal("Half", intel(0, 8, true), 0.5, 0.0, 0.0, 0.0, false, 0);
  std::uint8_t d[8] = {};
  EXPECT_EQ(hal::encode_signal(half, 1.25, SignalStatus::kOk, d, 8), SignalStatus::kOk);
  EXPECT_EQ(d[0], 3);  // 2.5 -> 3
  EXPECT_EQ(hal::encode_signal(half, -1.25, SignalStatus::kOk, d, 8), SignalStatus::kOk);
  EXPECT_EQ(d[0], 0xFD);  // -2.5 -> -3
  // No DBC range ([0|0]): the raw range of the field applies.
  EXPECT_EQ(hal::encode_signal(half, 100.0, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[0], 0x7F);
}

TEST(SignalCodecVectors, NegativeFactorAndOffset) {
  // 8-bit unsigned, physical = raw * -0.5 + 10, range [0|10] -> raw 0..20.
  constexpr hal::SignalDescriptor neg =
      hal::make_signal("Neg", motorola(7, 8), -0.5, 10.0, 0.0, 10.0, false, 0);
  static_assert(neg.key_min == 0U && neg.key_max == 20U, "swapped raw range");
  std::uint8_t d[8] = {4};
  double v = 0;
  EXPECT_EQ(hal::decode_signal(neg, d, 8, &v), SignalStatus::kOk);
  EXPECT_EQ(v, 8.0);
  d[0] = 40;  // physical -10: outside the range, value still given
  EXPECT_EQ(hal::decode_signal(neg, d, 8, &v), SignalStatus::kOutOfRange);
  EXPECT_EQ(v, -10.0);
  EXPECT_EQ(hal::encode_signal(neg, 2.5, SignalStatus::kOk, d, 8), SignalStatus::kOk);
  EXPECT_EQ(d[0], 15);
  EXPECT_EQ(hal::encode_signal(neg, 12.0, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[0], 0);
  EXPECT_EQ(hal::encode_signal(neg, -3.0, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[0], 20);
}

TEST(SignalCodecVectors, ValuesNeverGoOutAsTheInvalidPattern) {
  constexpr hal::SignalDescriptor speed =
      hal::make_signal("Speed", motorola(23, 16), 0.01, 0.0, 0.0, 0.0, true, 65535);
  std::uint8_t d[8] = {};
  EXPECT_EQ(hal::encode_signal(speed, 655.35, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[2], 0xFF);
  EXPECT_EQ(d[3], 0xFE);
  constexpr hal::SignalDescriptor no_invalid =
      hal::make_signal("X", intel(0, 8), 1.0, 0.0, 0.0, 0.0, false, 0);
  EXPECT_EQ(hal::encode_signal(no_invalid, 1.0, SignalStatus::kInvalid, d, 8),
            SignalStatus::kNoInvalidValue);
}

TEST(SignalCodecVectors, IntegerFields) {
  constexpr hal::SignalDescriptor counter =
      hal::make_signal("Ctr", motorola(11, 4), 1.0, 0.0, 0.0, 15.0, false, 0);
  constexpr hal::SignalDescriptor s12 =
      hal::make_signal("S12", intel(20, 12, true), 1.0, 0.0, 0.0, 0.0, false, 0);
  std::uint8_t d[8] = {};
  EXPECT_EQ(hal::encode_integer(counter, std::uint8_t{9}, SignalStatus::kOk, d, 8),
            SignalStatus::kOk);
  EXPECT_EQ(d[1], 0x09);
  EXPECT_EQ(hal::encode_integer(counter, 16, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[1], 0x0F);
  EXPECT_EQ(hal::encode_integer(counter, -1, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(d[1], 0x00);
  EXPECT_EQ(hal::encode_integer(s12, std::int16_t{-2048}, SignalStatus::kOk, d, 8),
            SignalStatus::kOk);
  EXPECT_EQ(d[2], 0x00);
  EXPECT_EQ(d[3], 0x80);
  std::int16_t v = 0;
  EXPECT_EQ(hal::decode_integer(s12, d, 8, &v), SignalStatus::kOk);
  EXPECT_EQ(v, -2048);
  EXPECT_EQ(hal::encode_integer(s12, std::int16_t{-3000}, SignalStatus::kOk, d, 8),
            SignalStatus::kSaturated);
  EXPECT_EQ(hal::decode_integer(s12, d, 8, &v), SignalStatus::kOk);
  EXPECT_EQ(v, -2048);
  EXPECT_EQ(hal::encode_integer(s12, 5000, SignalStatus::kOk, d, 8), SignalStatus::kSaturated);
  EXPECT_EQ(hal::decode_integer(s12, d, 8, &v), SignalStatus::kOk);
  EXPECT_EQ(v, 2047);
}

TEST(SignalCodecVectors, FrameChecks) {
  hal::CanFrame f{};
  f.id = 0x130;
  f.len = 8;
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kOk);
  EXPECT_EQ(hal::check_frame(f, 0x131, false, 8), hal::DecodeStatus::kWrongId);
  EXPECT_EQ(hal::check_frame(f, 0x130, true, 8), hal::DecodeStatus::kWrongId);
  f.len = 7;
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kWrongLength);
  f.len = 12;  // longer than classic CAN allows
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kWrongLength);
  f.fd = true;
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kOk);
  f.len = 200;
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kWrongLength);
  f.len = 8;
  f.remote = true;
  EXPECT_EQ(hal::check_frame(f, 0x130, false, 8), hal::DecodeStatus::kNotDataFrame);
}

}  // namespace
