// Status bitfield shared by every estimator step (PX4-style fault flags).
#pragma once

#include <cstdint>

namespace sideslip::core {

// Each step returns a bitfield; zero means a fused, healthy estimate.
enum StatusBit : std::uint32_t {
  kStatusOk = 0U,
  kStatusLowSpeed = 1U << 0U,              // u below min speed: kinematic beta, not fused
  kStatusSpeedRejected = 1U << 1U,         // u non-finite/out of range: previous value held
  kStatusSteeringRejected = 1U << 2U,      // delta non-finite/out of range: previous value held
  kStatusYawRateRejected = 1U << 3U,       // yaw-rate factor dropped this sample
  kStatusLateralAccelRejected = 1U << 4U,  // lateral-acceleration factor dropped this sample
  kStatusNotPositiveDefinite = 1U << 5U,   // a non-positive pivot was met; estimator restarted
  kStatusRestarted = 1U << 6U,             // window restarted from the initial prior
  kStatusWarmingUp = 1U << 7U,             // fewer samples than the window holds
  kStatusNoEstimate = 1U << 8U,            // nothing valid to report (output is zero)
  kStatusInvalidConfig = 1U << 9U,         // configuration failed validation
  kStatusCapacityExceeded = 1U << 10U,     // caller storage too small
  kStatusModelMismatch = 1U << 11U,        // consistency monitor failed; sigma inflated
  kStatusDiverged = 1U << 12U,             // Gauss-Newton diverged; window restarted
};

using Status = std::uint32_t;

// Bits that mean "this estimate must not be used". Model mismatch is one of them: the
// monitor fires when the data contradict the model's own uncertainty, so the number may be
// wrong by more than any band the model can state (docs/consistency-monitor.md).
constexpr Status kStatusInvalidMask = kStatusNotPositiveDefinite | kStatusNoEstimate |
                                      kStatusInvalidConfig | kStatusCapacityExceeded |
                                      kStatusModelMismatch | kStatusDiverged;

constexpr bool is_valid(Status s) {
  return (s & kStatusInvalidMask) == 0U;
}

}  // namespace sideslip::core
