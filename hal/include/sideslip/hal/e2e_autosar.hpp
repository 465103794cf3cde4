// AUTOSAR E2E CRCs and the profile 2 / profile 5 protection checks as OEM buses use them
// (header only, constexpr tables, no heap, no exceptions: usable on the ECU).
//
// CRCs (AUTOSAR SWS CRC Library parameters; check value = CRC of ASCII "123456789"):
//   CRC-8H2F   poly 0x2F, init 0xFF, xor-out 0xFF, no reflection   check 0xDF  (E2E profile 2)
//   CRC-16     poly 0x1021, init 0xFFFF, xor-out 0, no reflection  check 0x29B1 (E2E profile 5,
//              "CCITT-FALSE")
// Chained calls (Crc_CalculateCRC8H2F with IsFirstCall = FALSE) equal one CRC over the
// concatenated bytes; the functions below therefore take the byte ranges in order.
//
// Profile 2 (E2E_P02): byte 0 is the CRC, the low nibble of byte 1 the counter (0..15); the CRC
// covers bytes 1..len-1 followed by DataIDList[counter] (one byte per counter value).
// Profile 5 (E2E_P05): the CRC is 16 bits little-endian at `crc_offset` bytes, the counter the
// byte after it; the CRC covers the frame without the two CRC bytes followed by the data ID
// low byte then high byte.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sideslip/hal/e2e.hpp"

namespace sideslip::hal {

namespace detail {

constexpr std::array<std::uint8_t, 256> make_crc8_table(std::uint8_t poly) noexcept {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      const unsigned wide = crc;  // shift in unsigned: no signed promotion
      crc = ((wide & 0x80U) != 0U) ? static_cast<std::uint8_t>((wide << 1U) ^ poly)
                                   : static_cast<std::uint8_t>(wide << 1U);
    }
    table[i] = crc;
  }
  return table;
}

constexpr std::array<std::uint16_t, 256> make_crc16_ccitt_table() noexcept {
  std::array<std::uint16_t, 256> table{};
  for (std::size_t i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint16_t>(i << 8U);
    for (int bit = 0; bit < 8; ++bit) {
      const unsigned wide = crc;  // shift in unsigned: no signed promotion
      crc = ((wide & 0x8000U) != 0U) ? static_cast<std::uint16_t>((wide << 1U) ^ 0x1021U)
                                     : static_cast<std::uint16_t>(wide << 1U);
    }
    table[i] = crc;
  }
  return table;
}

inline constexpr std::array<std::uint8_t, 256> kCrc8H2FTable = make_crc8_table(0x2FU);
inline constexpr std::array<std::uint16_t, 256> kCrc16CcittTable = make_crc16_ccitt_table();

}  // namespace detail

// Running CRC-8H2F: start with kCrc8H2FInit, feed byte ranges, finish with crc8h2f_final.
constexpr std::uint8_t kCrc8H2FInit = 0xFFU;
constexpr std::uint8_t crc8h2f_update(std::uint8_t crc, const std::uint8_t* data,
                                      std::size_t len) noexcept {
  for (std::size_t i = 0; i < len; ++i) crc = detail::kCrc8H2FTable[crc ^ data[i]];
  return crc;
}
constexpr std::uint8_t crc8h2f_final(std::uint8_t crc) noexcept {
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}
constexpr std::uint8_t crc8h2f(const std::uint8_t* data, std::size_t len) noexcept {
  return crc8h2f_final(crc8h2f_update(kCrc8H2FInit, data, len));
}

constexpr std::uint16_t kCrc16CcittInit = 0xFFFFU;
constexpr std::uint16_t crc16_ccitt_update(std::uint16_t crc, const std::uint8_t* data,
                                           std::size_t len) noexcept {
  for (std::size_t i = 0; i < len; ++i) {
    const unsigned wide = crc;
    crc = static_cast<std::uint16_t>(
        ((wide << 8U) & 0xFFFFU) ^
        detail::kCrc16CcittTable[static_cast<std::uint8_t>((wide >> 8U) ^ data[i])]);
  }
  return crc;
}
constexpr std::uint16_t crc16_ccitt(const std::uint8_t* data, std::size_t len) noexcept {
  return crc16_ccitt_update(kCrc16CcittInit, data, len);
}

// Profile 2: the CRC byte 0 must carry for this frame (len >= 2).
constexpr std::uint8_t e2e_p02_crc(const std::uint8_t* frame, std::size_t len,
                                   const std::array<std::uint8_t, 16>& data_id_list) noexcept {
  const std::uint8_t counter = static_cast<std::uint8_t>(frame[1] & 0x0FU);
  std::uint8_t crc = crc8h2f_update(kCrc8H2FInit, frame + 1, len - 1);
  crc = crc8h2f_update(crc, &data_id_list[counter], 1);
  return crc8h2f_final(crc);
}

// Profile 1 (E2E_P01): CRC-8 SAE J1850 (poly 0x1D) in one byte at `crc_offset` bytes, a 4-bit
// counter 0..14. The AUTOSAR library call chain (Crc_CalculateCRC8 with start value 0xFF and
// IsFirstCall = FALSE, then CRC ^ 0xFF) amounts to poly 0x1D with register init 0x00 and no
// final XOR over: the data ID bytes the mode selects, then the frame without its CRC byte.
// Data ID modes: both (low byte, then high byte), alt (low byte for an even counter, high byte
// for an odd one), low (low byte only), nibble (low byte, then 0x00; the high byte's low nibble is
// sent in the frame and checked by the caller).
enum class E2eP01DataIdMode : std::uint8_t { kBoth = 0, kAlt, kLow, kNibble };

// (crc8_sae_j1850_update: the running CRC-8 SAE J1850 of hal/e2e.hpp.)
// Profile 1: the CRC the byte at crc_offset must carry (len > crc_offset).
constexpr std::uint8_t e2e_p01_crc(const std::uint8_t* frame, std::size_t len,
                                   std::size_t crc_offset, std::uint16_t data_id,
                                   E2eP01DataIdMode mode, std::uint8_t counter) noexcept {
  const std::uint8_t lo = static_cast<std::uint8_t>(data_id & 0xFFU);
  const std::uint8_t hi = static_cast<std::uint8_t>(data_id >> 8U);
  std::uint8_t id[2] = {lo, hi};
  std::size_t id_len = 2;
  switch (mode) {
    case E2eP01DataIdMode::kBoth:
      break;
    case E2eP01DataIdMode::kAlt:
      id[0] = (counter % 2U) == 0U ? lo : hi;
      id_len = 1;
      break;
    case E2eP01DataIdMode::kLow:
      id_len = 1;
      break;
    case E2eP01DataIdMode::kNibble:
      id[1] = 0U;
      break;
  }
  std::uint8_t crc = crc8_sae_j1850_update(0x00U, id, id_len);
  crc = crc8_sae_j1850_update(crc, frame, crc_offset);
  return crc8_sae_j1850_update(crc, frame + crc_offset + 1, len - crc_offset - 1);
}

// Profile 5: the CRC the two bytes at crc_offset must carry (len >= crc_offset + 2).
constexpr std::uint16_t e2e_p05_crc(const std::uint8_t* frame, std::size_t len,
                                    std::size_t crc_offset, std::uint16_t data_id) noexcept {
  std::uint16_t crc = crc16_ccitt_update(kCrc16CcittInit, frame, crc_offset);
  crc = crc16_ccitt_update(crc, frame + crc_offset + 2, len - crc_offset - 2);
  const std::uint8_t id[2] = {static_cast<std::uint8_t>(data_id & 0xFFU),
                              static_cast<std::uint8_t>(data_id >> 8U)};
  return crc16_ccitt_update(crc, id, 2);
}

}  // namespace sideslip::hal
