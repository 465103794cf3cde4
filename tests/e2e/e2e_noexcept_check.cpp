// Compiled with -fno-exceptions -fno-rtti: the E2E layer must build as firmware builds it.
#include "sideslip/hal/e2e.hpp"

namespace {
// Evaluated at compile time: the CRC and the protection are usable in constant expressions.
constexpr std::uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
static_assert(sideslip::hal::crc8_sae_j1850(kCheck, sizeof kCheck) == 0x4BU,
              "CRC-8 SAE J1850 check value");
}  // namespace

sideslip::hal::E2eStatus sideslip_e2e_noexcept_probe(const sideslip::hal::CanFrame& frame,
                                                     std::int64_t now_us) {
  static sideslip::hal::E2eReceiver receiver{sideslip::hal::E2eConfig{}};
  return receiver.on_frame(frame, now_us);
}
