// The blend of the Kalman filter and the saturating smoother (issue 12, item 3).
//
// Near the limit the two models err in opposite directions: the linear filter cannot saturate
// and under-reads |beta|, the saturating smoother with a believed friction over-reads it where
// that friction is too low. The blend runs both on every sample and reports their weighted
// average with the variance of the two-component mixture,
//
//     beta  = w beta_kf + (1 - w) beta_sat
//     sigma^2 = w sigma_kf^2 + (1 - w) sigma_sat^2 + w (1 - w) (beta_kf - beta_sat)^2,
//
// so the models' disagreement is in sigma. The weight follows the two models' own sigma_beta
// (their consistency monitors' band and verdict included):
//
//     w = w0 sigma_sat^(2p) / (w0 sigma_sat^(2p) + (1 - w0) sigma_kf^(2p)),
//
// p = 0 being the fixed weight w0; with p > 0 the model that is surer of itself gets more of
// the say. The shipped rule is the fixed weight (p = 0): on the zoo's training drives a p > 0
// only looked better while a win against the Kalman filter counted by any margin
// (docs/estimators.md, "Weighting by the models' sigma: tried, not shipped"). Its status is the
// union of both: usable only when both are (a model_mismatch or divergence of either is the
// blend's). One more physical gate: a measured |a_y| / gain above friction_margin x the believed mu
// g contradicts the friction the saturating model was given, so neither model's beta can be trusted
// there: the step gets kStatusModelMismatch and sigma_beta at least the monitor's mismatch floor
// and fraction of |beta|. w0 and the margin were chosen on the zoo's training seeds
// (docs/estimators.md, "The blend"). No heap; both components are the project's own estimators with
// their consistency monitors.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include "sideslip/core/kalman_filter.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/tyre_model.hpp"

namespace sideslip::core {

template <typename Scalar>
struct BlendConfig {
  // w0: the Kalman filter's weight (always with sigma_power 0, where both sigmas are equal
  // otherwise); the saturating smoother gets the rest. The lowest median beta RMSE over the
  // zoo's 183 training drives of the grid 0.3 .. 0.9 (docs/estimators.md).
  Scalar linear_weight{Scalar(0.8)};
  // p of the weight rule above: 0 (the fixed weight, shipped) .. 3. An integer, so that the
  // weight needs no pow on any target.
  int sigma_power{0};
  // The friction gate: |a_y measured| / lateral_accel_gain > friction_margin * max(front_mu,
  // rear_mu) * g is a mismatch. The largest of {0.6, 0.7, ..., 1.2} that left no sample wrong
  // by > 2 deg and usable on the training drives, a margin under the 3 deg that counts
  // (scripts/blend-gate-stats --proxy-deg 2; docs/consistency-monitor.md, "A margin").
  Scalar friction_margin{Scalar(0.7)};
};

template <typename Scalar>
ParamCheck validate(const BlendConfig<Scalar>& b) {
  if (!(std::isfinite(b.linear_weight) && b.linear_weight >= Scalar(0) &&
        b.linear_weight <= Scalar(1))) {
    return {"linear_weight", "must be finite and within [0, 1]"};
  }
  if (b.sigma_power < 0 || b.sigma_power > 3) return {"sigma_power", "must be 0, 1, 2 or 3"};
  if (!(std::isfinite(b.friction_margin) && b.friction_margin >= Scalar(0.5) &&
        b.friction_margin <= Scalar(10))) {
    return {"friction_margin", "must be finite and within [0.5, 10]"};
  }
  return {};
}

template <typename Scalar>
struct BlendOutput {
  Status status{kStatusNoEstimate};
  Estimate<Scalar> estimate{};
  Status linear_status{kStatusNoEstimate};      // the Kalman filter's own
  Status saturating_status{kStatusNoEstimate};  // the saturating smoother's own
};

// The Kalman filter's weight w of the rule above for one step. Both variances are divided by
// the larger, so that sigma^(2p) cannot underflow in float for sigmas down to ~1e-7 rad and the
// denominator is at least min(w0, 1 - w0); w0 itself when p is 0, w0 is 0 or 1, or either
// variance is not a finite number or the larger is not positive (no sigma to go by).
template <typename Scalar>
Scalar blend_linear_weight(const BlendConfig<Scalar>& b, Scalar linear_sigma_rad,
                           Scalar saturating_sigma_rad) {
  const Scalar w0 = b.linear_weight;
  if (b.sigma_power <= 0 || !(w0 > Scalar(0)) || !(w0 < Scalar(1))) return w0;
  const Scalar var_linear = linear_sigma_rad * linear_sigma_rad;
  const Scalar var_saturating = saturating_sigma_rad * saturating_sigma_rad;
  const Scalar larger = var_linear > var_saturating ? var_linear : var_saturating;
  // Written so that a NaN fails every comparison and leaves w0.
  const Scalar most = std::numeric_limits<Scalar>::max();
  if (!(var_linear <= most && var_saturating <= most &&
        larger >= std::numeric_limits<Scalar>::min())) {
    return w0;
  }
  const Scalar ratio_linear = var_linear / larger;
  const Scalar ratio_saturating = var_saturating / larger;
  Scalar pow_linear{1};
  Scalar pow_saturating{1};
  for (int i = 0; i < b.sigma_power; ++i) {
    pow_linear *= ratio_linear;
    pow_saturating *= ratio_saturating;
  }
  const Scalar num = w0 * pow_saturating;
  return num / (num + (Scalar(1) - w0) * pow_linear);
}

// The combination rule above at the Kalman filter's weight linear_weight. A component without an
// estimate (kStatusNoEstimate) leaves the other's estimate with the union of both statuses minus
// kStatusNoEstimate plus kStatusModelMismatch: the blend is then not the two models it claims, so
// it is not usable whatever flags the failed one carried. With neither, zeros and
// kStatusNoEstimate.
template <typename Scalar>
BlendOutput<Scalar> blend_estimates(Scalar linear_weight, const Estimate<Scalar>& linear,
                                    Status linear_status, const Estimate<Scalar>& saturating,
                                    Status saturating_status) {
  BlendOutput<Scalar> o;
  o.linear_status = linear_status;
  o.saturating_status = saturating_status;
  const bool have_linear = (linear_status & kStatusNoEstimate) == 0U;
  const bool have_saturating = (saturating_status & kStatusNoEstimate) == 0U;
  o.status = linear_status | saturating_status;
  if (have_linear && have_saturating) {
    const Scalar w = linear_weight;
    const Scalar v = Scalar(1) - w;
    const Scalar d = linear.state.beta_rad - saturating.state.beta_rad;
    o.estimate.state.beta_rad = w * linear.state.beta_rad + v * saturating.state.beta_rad;
    o.estimate.state.yaw_rate_radps =
        w * linear.state.yaw_rate_radps + v * saturating.state.yaw_rate_radps;
    const Scalar var = w * linear.beta_sigma_rad * linear.beta_sigma_rad +
                       v * saturating.beta_sigma_rad * saturating.beta_sigma_rad + w * v * d * d;
    o.estimate.beta_sigma_rad = std::sqrt(var);
  } else if (have_linear || have_saturating) {
    o.estimate = have_linear ? linear : saturating;
    o.status = (o.status & ~kStatusNoEstimate) | kStatusModelMismatch;
  }
  return o;
}

// The blended estimator: the Kalman filter and the saturating fixed-lag smoother (lag 0) on the
// same samples. Capacity bounds the saturating window (configure picks 1 .. Capacity);
// MonitorCapacity the NIS window of both components' monitors (their rings are most of the
// blend's RAM: 400 cells hold any window a config may set; an ECU image builds the window it
// uses, and configure refuses a longer one).
template <typename Scalar, std::size_t Capacity = 5, int MaxIterations = 8,
          int MonitorCapacity = kMonitorCapacity>
class KalmanSaturatingBlend {
 public:
  using Ring = RunningConsistencyMonitor<Scalar, MonitorCapacity>;
  using Kalman = LinearKalmanFilter<Scalar, Ring>;
  using Saturating =
      FixedLagWindow<SaturatingWindowModel<Scalar, false, MaxIterations, Ring>, Capacity>;

  Status configure(const EstimatorConfig<Scalar>& cfg, const KalmanConfig<Scalar>& kalman,
                   const SaturatingConfig<Scalar>& saturating, const BlendConfig<Scalar>& blend,
                   std::size_t window = Capacity) {
    configured_ = false;
    check_ = validate(blend);
    if (!check_.ok()) return kStatusInvalidConfig;
    if (kf_.configure(cfg, kalman) != kStatusOk) {
      check_ = kf_.check();
      return kStatusInvalidConfig;
    }
    if (sat_.configure(cfg, saturating, window) != kStatusOk) {
      check_ = sat_.check();
      return kStatusInvalidConfig;
    }
    blend_ = blend;
    // The monitor's friction gate on the reading as the accelerometer gives it (hold 0), with the
    // Kalman filter's mismatch floor: limit margin * gain * max(mu) * g.
    gate_ = kalman.monitor;
    gate_.friction_mu =
        saturating.front_mu > saturating.rear_mu ? saturating.front_mu : saturating.rear_mu;
    gate_.friction_utilisation = blend.friction_margin * saturating.lateral_accel_gain;
    gate_.friction_hold_samples = 0;
    friction_.reset();
    configured_ = true;
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }

  void reset() {
    kf_.reset();
    sat_.reset();
  }

  BlendOutput<Scalar> step(const Sample<Scalar>& in) {
    if (!configured_) {
      BlendOutput<Scalar> o;
      o.status = kStatusInvalidConfig | kStatusNoEstimate;
      return o;
    }
    const KalmanOutput<Scalar> k = kf_.step(in);
    const auto s = sat_.step(in);
    Estimate<Scalar> se{};
    Status ss = s.status;
    if (!sat_.estimate_at_lag(0, &se)) ss |= kStatusNoEstimate;  // defensive: lag 0 always reads
    const Scalar w = blend_linear_weight(blend_, k.estimate.beta_sigma_rad, se.beta_sigma_rad);
    BlendOutput<Scalar> o = blend_estimates(w, k.estimate, k.status, se, ss);
    // The friction gate, on steps both models fused with an a_y the input gate accepted.
    const Status both = k.status | ss;
    const bool judged =
        (both & (kStatusLowSpeed | kStatusNoEstimate | kStatusLateralAccelRejected)) == 0U;
    if (friction_.step(gate_, in.lateral_accel_mps2, judged)) {
      o.status |= kStatusModelMismatch;
      const Scalar floor = detail::mismatch_sigma_floor(gate_, o.estimate.state.beta_rad);
      if (o.estimate.beta_sigma_rad < floor) o.estimate.beta_sigma_rad = floor;
    }
    return o;
  }

  // |a_y| beyond which the friction gate flags a step (m/s^2 as the accelerometer reads it).
  Scalar lateral_accel_limit_mps2() const {
    return gate_.friction_utilisation * gate_.friction_mu *
           static_cast<Scalar>(kStandardGravityMps2);
  }

 private:
  Kalman kf_{};
  Saturating sat_{};
  BlendConfig<Scalar> blend_{};
  ConsistencyMonitorConfig<Scalar> gate_{};  // its friction gate and mismatch floor
  detail::FrictionHold<Scalar> friction_{};
  ParamCheck check_{};
  bool configured_{false};
};

}  // namespace sideslip::core
