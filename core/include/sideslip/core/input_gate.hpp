// Per-sample input validation shared by every estimator: rejects non-finite or
// out-of-range signals, holds the last valid speed and steering angle, and
// decides whether the sample may be fused.
#pragma once

#include <cmath>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/status.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::core {

template <typename Scalar>
struct GatedSample {
  Sample<Scalar> sample{};  // with held substitutes for rejected inputs
  bool use_yaw_rate{false};
  bool use_lateral_accel{false};
  bool fuse{false};  // false: low speed or no valid speed yet
  Status status{kStatusOk};
};

template <typename Scalar>
class InputGate {
 public:
  void reset() {
    have_speed_ = false;
    have_steering_ = false;
    speed_mps_ = Scalar(0);
    steering_rad_ = Scalar(0);
  }

  // The start of every estimator's step(): the gated sample, whose status starts the step's.
  // For an estimator that is not configured: kStatusInvalidConfig | kStatusNoEstimate, not
  // fused, and the gate untouched (the caller then ends the step). Returned by value, so the
  // configured path constructs the gated sample in place (no copy on the ECU's step).
  GatedSample<Scalar> open_step(bool configured, const InputLimits<Scalar>& lim,
                                const Sample<Scalar>& in) {
    if (!configured) {
      GatedSample<Scalar> g;
      g.status = kStatusInvalidConfig | kStatusNoEstimate;
      return g;
    }
    return gate(lim, in);
  }

  GatedSample<Scalar> gate(const InputLimits<Scalar>& lim, const Sample<Scalar>& in) {
    GatedSample<Scalar> out;
    out.sample = in;
    const bool speed_ok = std::isfinite(in.speed_mps) && in.speed_mps >= Scalar(0) &&
                          in.speed_mps <= lim.max_speed_mps;
    if (speed_ok) {
      speed_mps_ = in.speed_mps;
      have_speed_ = true;
    } else {
      out.status |= kStatusSpeedRejected;
      out.sample.speed_mps = speed_mps_;
    }
    const bool steering_ok = std::isfinite(in.steering_angle_rad) &&
                             std::fabs(in.steering_angle_rad) <= lim.max_steering_angle_rad;
    if (steering_ok) {
      steering_rad_ = in.steering_angle_rad;
      have_steering_ = true;
    } else {
      out.status |= kStatusSteeringRejected;
      out.sample.steering_angle_rad = steering_rad_;
    }
    out.use_yaw_rate =
        std::isfinite(in.yaw_rate_radps) && std::fabs(in.yaw_rate_radps) <= lim.max_yaw_rate_radps;
    if (!out.use_yaw_rate) {
      out.status |= kStatusYawRateRejected;
      out.sample.yaw_rate_radps = Scalar(0);
    }
    out.use_lateral_accel = std::isfinite(in.lateral_accel_mps2) &&
                            std::fabs(in.lateral_accel_mps2) <= lim.max_lateral_accel_mps2;
    if (!out.use_lateral_accel) {
      out.status |= kStatusLateralAccelRejected;
      out.sample.lateral_accel_mps2 = Scalar(0);
    }
    out.fuse = have_speed_ && have_steering_ && out.sample.speed_mps >= lim.min_speed_mps;
    if (!out.fuse) out.status |= kStatusLowSpeed;
    return out;
  }

 private:
  Scalar speed_mps_{0};
  Scalar steering_rad_{0};
  bool have_speed_{false};
  bool have_steering_{false};
};

// What every estimator reports for a sample it does not fuse (low speed):
// the kinematic beta, the measured yaw rate when valid, no covariance.
template <typename Scalar>
Estimate<Scalar> low_speed_estimate(const ModelConstants<Scalar>& c,
                                    const GatedSample<Scalar>& gs) {
  Estimate<Scalar> e;
  e.state.beta_rad = kinematic_beta(c, gs.sample.steering_angle_rad);
  e.state.yaw_rate_radps = gs.use_yaw_rate ? gs.sample.yaw_rate_radps : Scalar(0);
  e.beta_sigma_rad = Scalar(0);
  return e;
}

}  // namespace sideslip::core
