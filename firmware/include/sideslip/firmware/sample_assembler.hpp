// Sample assembly: the latest valid value of each input signal, with its age,
// turned into one estimator sample per 10 ms cycle.
//
// Why a trigger signal: the bus carries each message at its own cycle and
// phase, so a sample is assembled when the cycle's last message (by default
// the yaw rate, the inertial sensor being the time master of an ESC cluster)
// arrives. Assembly therefore depends only on the order of frames, not on
// receive-time jitter, which makes a replay through a real bus compute the
// same bits as an offline run of the same log. If the trigger stops, the
// application falls back to its own timer (see EcuApplication).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "sideslip/core/types.hpp"

namespace sideslip::firmware {

enum class InputSignal : std::uint8_t {
  kYawRate = 0,
  kLateralAccel = 1,
  kSteeringAngle = 2,  // road-wheel angle (hand-wheel / steering ratio)
  kSpeed = 3,
};
constexpr std::size_t kInputSignalCount = 4;

constexpr std::size_t index_of(InputSignal s) {
  return static_cast<std::size_t>(s);
}

// Per-signal bit masks used in status words (bit i = InputSignal i).
constexpr std::uint8_t signal_bit(InputSignal s) {
  return static_cast<std::uint8_t>(1U << index_of(s));
}

struct AssemblerConfig {
  // A signal this old is stale. EcuApplication sets it from the generated codec (the DBC's
  // InputStaleCycles times the message's cycle time); 0, the default, is never fresh.
  std::int64_t staleness_limit_us[kInputSignalCount]{};
};

template <typename Scalar>
struct AssembledSample {
  core::Sample<Scalar> sample{};  // stale signals are NaN: the core rejects them
  std::uint8_t stale_mask{0};     // signal_bit() of each stale signal
  std::int64_t time_us{0};
};

template <typename Scalar>
class SampleAssembler {
 public:
  explicit SampleAssembler(const AssemblerConfig& cfg = AssemblerConfig{}) : cfg_(cfg) {}

  void reset() {
    for (std::size_t i = 0; i < kInputSignalCount; ++i) have_[i] = false;
  }

  // A decoded, E2E-checked value in SI units, received at t_us.
  void update(InputSignal s, Scalar value, std::int64_t t_us) {
    const std::size_t i = index_of(s);
    value_[i] = value;
    time_us_[i] = t_us;
    have_[i] = true;
  }

  AssembledSample<Scalar> assemble(std::int64_t now_us) const {
    AssembledSample<Scalar> a;
    a.time_us = now_us;
    Scalar v[kInputSignalCount];
    for (std::size_t i = 0; i < kInputSignalCount; ++i) {
      // Stale once its age reaches the limit; a value newer than now (a step
      // placed on the cycle grid after later frames arrived) is fresh.
      const bool fresh = have_[i] && now_us - time_us_[i] < cfg_.staleness_limit_us[i];
      if (fresh) {
        v[i] = value_[i];
      } else {
        v[i] = std::numeric_limits<Scalar>::quiet_NaN();
        a.stale_mask = static_cast<std::uint8_t>(a.stale_mask | (1U << i));
      }
    }
    a.sample.yaw_rate_radps = v[index_of(InputSignal::kYawRate)];
    a.sample.lateral_accel_mps2 = v[index_of(InputSignal::kLateralAccel)];
    a.sample.steering_angle_rad = v[index_of(InputSignal::kSteeringAngle)];
    a.sample.speed_mps = v[index_of(InputSignal::kSpeed)];
    return a;
  }

 private:
  AssemblerConfig cfg_;
  Scalar value_[kInputSignalCount]{};
  std::int64_t time_us_[kInputSignalCount]{};
  bool have_[kInputSignalCount]{};
};

}  // namespace sideslip::firmware
