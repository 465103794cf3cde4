// AUTOSAR E2E CRCs (hal/include/sideslip/hal/e2e_autosar.hpp) against the check values and test
// vectors of the AUTOSAR SWS CRC Library tables (CRC-8H2F and CRC-16 CCITT), and the profile 2
// / 5 CRC placement against an independent bit-by-bit computation (values computed once with a
// bitwise Python CRC and written here). Profile 1's values come from a bitwise Python model of
// the AUTOSAR library call chain itself (Crc_CalculateCRC8: init 0xFF, xor-out 0xFF, a later call
// un-XORs its start value; P01: data ID with start value 0xFF and IsFirstCall FALSE, the bytes
// before and after the CRC, then CRC ^ 0xFF), not of the shortcut e2e_p01_crc takes.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "sideslip/hal/e2e_autosar.hpp"

namespace hal = sideslip::hal;

namespace {

struct Vector {
  std::vector<std::uint8_t> data;
  std::uint8_t crc8h2f;
  std::uint16_t crc16;
};

// AUTOSAR SWS CRC Library, "Check value / Magic check" tables for CRC8H2F and CRC16.
const Vector kVectors[] = {
    {{0x00, 0x00, 0x00, 0x00}, 0x12, 0x84C0},
    {{0xF2, 0x01, 0x83}, 0xC2, 0xD374},
    {{0x0F, 0xAA, 0x00, 0x55}, 0xC6, 0x2023},
    {{0x00, 0xFF, 0x55, 0x11}, 0x77, 0xB8F9},
    {{0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF}, 0x11, 0xF53F},
    {{0x92, 0x6B, 0x55}, 0x33, 0x0745},
    {{0xFF, 0xFF, 0xFF, 0xFF}, 0x6C, 0x1D0F},
};

TEST(E2eAutosar, CrcCheckValues) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(hal::crc8h2f(check, sizeof check), 0xDFU);
  EXPECT_EQ(hal::crc16_ccitt(check, sizeof check), 0x29B1U);
  EXPECT_EQ(hal::crc8h2f(check, 0), 0x00U);  // empty input: init ^ xor-out
}

TEST(E2eAutosar, CrcTestVectorsOfTheSpecification) {
  for (const Vector& v : kVectors) {
    EXPECT_EQ(hal::crc8h2f(v.data.data(), v.data.size()), v.crc8h2f);
    EXPECT_EQ(hal::crc16_ccitt(v.data.data(), v.data.size()), v.crc16);
  }
}

TEST(E2eAutosar, ChainedUpdatesEqualOneCrcOverTheConcatenation) {
  const std::uint8_t a[] = {0x33, 0x22, 0x55, 0xAA};
  const std::uint8_t b[] = {0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  std::uint8_t c8 = hal::crc8h2f_update(hal::kCrc8H2FInit, a, sizeof a);
  c8 = hal::crc8h2f_final(hal::crc8h2f_update(c8, b, sizeof b));
  EXPECT_EQ(c8, 0x11U);
  std::uint16_t c16 = hal::crc16_ccitt_update(hal::kCrc16CcittInit, a, sizeof a);
  EXPECT_EQ(hal::crc16_ccitt_update(c16, b, sizeof b), 0xF53FU);
}

TEST(E2eAutosar, Profile2CrcCoversBytesOneOnAndTheCountersDataId) {
  std::array<std::uint8_t, 16> ids{};
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint8_t>(i * 0x11U);
  std::uint8_t frame[] = {0x00, 0x03, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  EXPECT_EQ(hal::e2e_p02_crc(frame, sizeof frame, ids), 0x1EU);
  frame[0] = 0xAB;  // byte 0 (the CRC itself) is not covered
  EXPECT_EQ(hal::e2e_p02_crc(frame, sizeof frame, ids), 0x1EU);
  frame[1] = 0x04;  // another counter: another data ID and another CRC
  EXPECT_NE(hal::e2e_p02_crc(frame, sizeof frame, ids), 0x1EU);
}

TEST(E2eAutosar, Profile5CrcSkipsItsOwnBytesAndAppendsTheDataIdLittleEndian) {
  std::uint8_t frame[] = {0x00, 0x00, 0x07, 0xA1, 0xB2, 0xC3, 0xD4, 0xE5};
  EXPECT_EQ(hal::e2e_p05_crc(frame, sizeof frame, 0, 0x1234), 0xF4DFU);
  frame[0] = 0xFF;
  frame[1] = 0xEE;
  EXPECT_EQ(hal::e2e_p05_crc(frame, sizeof frame, 0, 0x1234), 0xF4DFU);
  EXPECT_NE(hal::e2e_p05_crc(frame, sizeof frame, 0, 0x3412), 0xF4DFU);
}

TEST(E2eAutosar, Profile1CrcFollowsTheLibraryCallChainInEveryDataIdMode) {
  std::uint8_t frame[] = {0x00, 0x03, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66};
  using Mode = hal::E2eP01DataIdMode;
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kBoth, 3), 0x7AU);
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kLow, 3), 0x21U);
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kAlt, 3), 0xD1U);  // odd: high
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kNibble, 3), 0x5DU);
  frame[0] = 0xAB;  // the CRC byte itself is not covered
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kBoth, 3), 0x7AU);
  frame[1] = 0x02;  // alt with an even counter: the low byte
  EXPECT_EQ(hal::e2e_p01_crc(frame, sizeof frame, 0, 0x1234, Mode::kAlt, 2), 0x7CU);
  // A CRC in the middle: the bytes before it, then after it.
  const std::uint8_t mid[] = {0x11, 0x22, 0x00, 0x05, 0x44};
  EXPECT_EQ(hal::e2e_p01_crc(mid, sizeof mid, 2, 0x0A5C, Mode::kBoth, 5), 0x65U);
}

}  // namespace
