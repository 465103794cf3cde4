// The estimator an EcuApplication steps (its Estimator parameter, ecu_app.hpp): one small
// interface over the core's estimators, so that the application's bus, E2E and output logic
// is the same whichever runs. An estimator here provides
//   struct Options;                      what it needs beyond core::EstimatorConfig
//   static constexpr size_t kMaxOutputLag;  the largest lag it can transmit
//   Status configure(const EstimatorConfig&, const ConsistencyMonitorConfig&, const Options&);
//   ParamCheck check() const;            the field a rejected configure() names
//   SmootherOutput step(const Sample&);  one 10 ms step
//   bool estimate_at_lag(size_t lag, Estimate*) const;
// Static dispatch only (a template parameter, no virtual call in the cycle), no heap.
#pragma once

#include <cstddef>

#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/model_blend.hpp"

namespace sideslip::firmware {

// The ECU's default: the fixed-lag smoother (fgls, marginal prior) with its consistency monitor
// (O(1) ring, docs/consistency-monitor.md). Any lag of its window can be transmitted.
template <typename Scalar, std::size_t WindowLength>
class FixedLagEcuEstimator {
 public:
  using Smoother = core::FixedLagSmoother<Scalar, WindowLength>;
  struct Options {};  // everything is in EcuConfig
  static constexpr std::size_t kMaxOutputLag = WindowLength - 1;

  core::Status configure(const core::EstimatorConfig<Scalar>& estimator,
                         const core::ConsistencyMonitorConfig<Scalar>& monitor,
                         const Options& /*options*/) {
    typename Smoother::Settings settings;
    settings.monitor = monitor;
    return smoother_.configure(estimator, settings);
  }
  core::ParamCheck check() const { return smoother_.check(); }
  core::SmootherOutput<Scalar> step(const core::Sample<Scalar>& sample) {
    return smoother_.step(sample);
  }
  bool estimate_at_lag(std::size_t lag, core::Estimate<Scalar>* e) const {
    return smoother_.estimate_at_lag(lag, e);
  }
  const Smoother& smoother() const { return smoother_; }

 private:
  Smoother smoother_{};
};

// The blend of the Kalman filter and the saturating smoother (core/model_blend.hpp) as the ECU's
// estimator: lag 0 only (the Kalman filter has no window to look back into). Its monitors are its
// components' own, with their own defaults (the saturating one's differ from the linear
// ones'), so they are configured in Options, and EcuConfig::monitor, the fixed-lag smoother's, is
// not used: a platform applies a vehicle file's [monitor] band to Options::kalman.monitor and
// Options::saturating.monitor, as `sideslip estimate --estimator blend` does. MonitorCapacity:
// the cells of each component's monitor ring (their RAM), 100 by default as the fixed-lag
// smoother's; a longer NIS window in Options is refused by configure().
template <typename Scalar>
struct BlendEcuOptions {
  core::KalmanConfig<Scalar> kalman{};
  // Its front_mu / rear_mu: the friction the saturating model believes (the platform states it);
  // gauss_newton_iterations: the largest part of the step's cost on the ECU.
  core::SaturatingConfig<Scalar> saturating{};
  core::BlendConfig<Scalar> blend{};
  std::size_t saturating_window{5};  // 1 .. the estimator's SaturatingWindowLength
};

template <typename Scalar, std::size_t SaturatingWindowLength = 5, int MaxIterations = 8,
          int MonitorCapacity = core::kLinearMonitorCapacity>
class BlendEcuEstimator {
 public:
  using Blend =
      core::KalmanSaturatingBlend<Scalar, SaturatingWindowLength, MaxIterations, MonitorCapacity>;
  using Options = BlendEcuOptions<Scalar>;
  static constexpr std::size_t kMaxOutputLag = 0;

  core::Status configure(const core::EstimatorConfig<Scalar>& estimator,
                         const core::ConsistencyMonitorConfig<Scalar>& /*monitor*/,
                         const Options& options) {
    have_estimate_ = false;
    const core::Status s = blend_.configure(estimator, options.kalman, options.saturating,
                                            options.blend, options.saturating_window);
    check_ = blend_.check();
    return s;
  }
  core::ParamCheck check() const { return check_; }

  // The blend's lag-0 estimate as the window's newest (and oldest: a window of one); no
  // one-step prediction (predicted stays zero). window_samples is 0 at low speed (both give
  // their kinematic estimate) or when neither model has an estimate, else 1 (with one model's
  // estimate only, the blend reports it flagged model_mismatch: model_blend.hpp).
  core::SmootherOutput<Scalar> step(const core::Sample<Scalar>& sample) {
    const core::BlendOutput<Scalar> b = blend_.step(sample);
    core::SmootherOutput<Scalar> o;
    o.status = b.status;
    o.newest = b.estimate;
    o.window_start = b.estimate;
    const bool fused = (b.status & (core::kStatusLowSpeed | core::kStatusNoEstimate)) == 0U;
    o.window_samples = fused ? 1U : 0U;
    last_ = b.estimate;
    have_estimate_ = fused;
    return o;
  }
  bool estimate_at_lag(std::size_t lag, core::Estimate<Scalar>* e) const {
    if (lag != 0U || !have_estimate_) return false;
    *e = last_;
    return true;
  }
  const Blend& blend() const { return blend_; }

 private:
  core::Estimate<Scalar> last_{};
  core::ParamCheck check_{};
  bool have_estimate_{false};
  Blend blend_{};
};

}  // namespace sideslip::firmware
