// The consistency monitor shared by the estimators that carry one (issue 12 item 4; rules and
// the data their values were chosen on: docs/consistency-monitor.md). Per fused step the
// estimator hands in the normalised innovation squared (NIS) of that step's measurements
// (plus, where it has them, post-fit residuals) and its lag-0 beta; the monitor keeps a ring
// of the last nis_window_samples steps and returns the verdict:
//   - windowed NIS above the chi-square quantile of its degrees of freedom: mismatch, sigma
//     inflated by sqrt(NIS / dof);
//   - the rear slip angle the beta implies, alpha_r = -beta + lr r / u, beyond
//     beta_bound_base_rad + beta_bound_per_g_rad |a_y| / g: mismatch;
//   - beta's change over the window against the kinematic rate a_y / u - r integrated over it
//     (beyond beta_drift_margin_rad + beta_drift_fraction * the integral of |a_y / u|, or
//     beta_drift_fraction_outward when the excess has the turn's sign): mismatch;
//   - while mismatched, sigma_beta is at least max(mismatch_sigma_floor_rad,
//     mismatch_sigma_fraction |beta|, the excess of the two gates);
//   - always, the model band sqrt(model_sigma_base_rad^2 + (model_sigma_rear_slip_fraction
//     alpha_r)^2) is added in quadrature: the error the vehicle parameters bring (a rear
//     stiffness off by a fraction f moves beta by f alpha_r), which no model's own covariance
//     holds.
// Fixed capacity, no heap, no exceptions.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "sideslip/core/config.hpp"
#include "sideslip/core/input_gate.hpp"
#include "sideslip/core/tyre_model.hpp"

namespace sideslip::core {

// Capacity of the monitor's ring (nis_window_samples <= this).
constexpr int kMonitorCapacity = 400;

template <typename Scalar>
struct ConsistencyMonitorConfig {
  bool enabled{true};
  // NIS of the newest sample's measurement innovations, summed over the last
  // nis_window_samples fused steps, against the chi-square quantile of that many degrees of
  // freedom at the one-sided normal quantile nis_z (Wilson-Hilferty).
  int nis_window_samples{100};
  Scalar nis_z{Scalar(3.09)};  // P(false alarm) ~ 1e-3 per step for a consistent model
  // Plausibility of beta through the rear slip angle it implies, alpha_r = -beta + lr r / u
  // (single-track kinematics): |alpha_r| <= beta_bound_base_rad + beta_bound_per_g_rad |a_y|/g
  // (a rear axle of at least 10 /rad per unit load, plus a margin).
  Scalar beta_bound_base_rad{Scalar(0.03)};
  Scalar beta_bound_per_g_rad{Scalar(0.10)};
  // Over the NIS window: |(beta_now - beta_then) - sum dt (a_y/(gain u) - r)|
  //   <= beta_drift_margin_rad + beta_drift_fraction sum dt |a_y/(gain u)|.
  Scalar beta_drift_margin_rad{Scalar(0.02)};
  Scalar beta_drift_fraction{Scalar(0.1)};
  // The same where the excess has the sign of the window's sum of a_y/u (beta lagging behind a
  // car that slides out of the turn; a roll-contaminated a_y errs the other way): true-beta
  // drift needed at most 0.016 there on the zoo's training seeds (docs/consistency-monitor.md).
  Scalar beta_drift_fraction_outward{Scalar(0.03)};
  // While mismatched, sigma_beta is at least max(floor, fraction |beta|): the model's own band
  // is not trusted; at fraction 0.5 the 2-sigma band reaches beta = 0.
  Scalar mismatch_sigma_floor_rad{Scalar(0.035)};
  Scalar mismatch_sigma_fraction{Scalar(0.5)};
  // The model band, added to sigma_beta in quadrature on every monitored step: beta = lr r/u -
  // alpha_r, and the rear slip angle alpha_r = F_r / C_r errs by the rear stiffness's relative
  // error (a user's file is off by up to 30 %; roll, load transfer and tyre shape add to it),
  // plus a base for the sensors' offsets (steering zero, a_y bias). Chosen on the zoo's
  // training seeds (scripts/coverage-band-stats --with-friction-gate --min-drive-coverage 85,
  // both pools): of the grid pairs for which every training drive of every configuration has
  // 2-sigma coverage >= 85 % (a margin over issue 12's 80 %), the one with the lowest mean
  // pooled coverage (docs/consistency-monitor.md, "The band with a margin"). Before: 0.001 rad
  // with 0.4 (needing 80 %), 0.5 before the friction gates' floor was counted.
  Scalar model_sigma_base_rad{Scalar(0.002)};
  Scalar model_sigma_rear_slip_fraction{Scalar(0.3)};
  // The friction gate: a linear (or tanh) model's beta is not trusted near the friction limit,
  // where the car's tyres leave the model while r and a_y stay consistent with it. With a
  // believed road friction friction_mu > 0 (peak a_y / g; 0: unknown, the gate is off), a step
  // whose |a_y| / gain exceeds friction_utilisation * friction_mu * g, and the
  // friction_hold_samples steps after it (beta lags the force), are mismatched. The values here
  // are the linear fixed-lag smoother's (the ECU's); the Kalman filter and the saturating
  // smoother have their own (kalman_monitor_defaults, saturating_monitor_defaults). Each was
  // chosen on the zoo's training seeds (scripts/friction-gate-stats --proxy-deg 2): the largest
  // utilisation, then the shortest hold, with no training sample wrong by > 2 deg and usable, a
  // margin under the 3 deg that counts (docs/consistency-monitor.md, "A margin": gates chosen
  // at the 3-deg edge of the training drives failed on held-out cars).
  Scalar friction_mu{Scalar(0)};
  Scalar friction_utilisation{Scalar(0.5)};
  int friction_hold_samples{25};
};

// The Kalman filter's friction gate (ConsistencyMonitorConfig: how it was chosen).
template <typename Scalar>
ConsistencyMonitorConfig<Scalar> kalman_monitor_defaults() {
  ConsistencyMonitorConfig<Scalar> mc{};
  mc.friction_utilisation = Scalar(0.7);
  mc.friction_hold_samples = 25;
  return mc;
}

template <typename Scalar>
ParamCheck validate(const ConsistencyMonitorConfig<Scalar>& mc) {
  if (mc.nis_window_samples < 1 || mc.nis_window_samples > kMonitorCapacity) {
    return {"nis_window_samples", "must be in 1..400"};
  }
  const auto in = [](Scalar v, Scalar lo, Scalar hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
  };
  if (!in(mc.nis_z, Scalar(0), Scalar(10))) return {"nis_z", "must be in [0, 10]"};
  if (!in(mc.beta_bound_base_rad, Scalar(0), Scalar(1.5))) {
    return {"beta_bound_base_rad", "must be in [0, 1.5]"};
  }
  if (!in(mc.beta_bound_per_g_rad, Scalar(0), Scalar(1.5))) {
    return {"beta_bound_per_g_rad", "must be in [0, 1.5]"};
  }
  if (!in(mc.beta_drift_margin_rad, Scalar(0), Scalar(1.5))) {
    return {"beta_drift_margin_rad", "must be in [0, 1.5]"};
  }
  if (!in(mc.beta_drift_fraction, Scalar(0), Scalar(10))) {
    return {"beta_drift_fraction", "must be in [0, 10]"};
  }
  if (!in(mc.beta_drift_fraction_outward, Scalar(0), Scalar(10))) {
    return {"beta_drift_fraction_outward", "must be in [0, 10]"};
  }
  if (!in(mc.mismatch_sigma_floor_rad, Scalar(0), Scalar(1.5))) {
    return {"mismatch_sigma_floor_rad", "must be in [0, 1.5]"};
  }
  if (!in(mc.mismatch_sigma_fraction, Scalar(0), Scalar(10))) {
    return {"mismatch_sigma_fraction", "must be in [0, 10]"};
  }
  if (!in(mc.model_sigma_base_rad, Scalar(0), Scalar(1.5))) {
    return {"model_sigma_base_rad", "must be in [0, 1.5]"};
  }
  if (!in(mc.model_sigma_rear_slip_fraction, Scalar(0), Scalar(10))) {
    return {"model_sigma_rear_slip_fraction", "must be in [0, 10]"};
  }
  // 0: the gate off; else a physical friction (a value that float cannot hold stays refused).
  if (!(mc.friction_mu == Scalar(0) || in(mc.friction_mu, Scalar(0.05), Scalar(3)))) {
    return {"friction_mu", "must be 0 (off) or in [0.05, 3]"};
  }
  if (!in(mc.friction_utilisation, Scalar(0.05), Scalar(10))) {
    return {"friction_utilisation", "must be in [0.05, 10]"};
  }
  if (mc.friction_hold_samples < 0 || mc.friction_hold_samples > 10000) {
    return {"friction_hold_samples", "must be in 0..10000"};
  }
  return {};
}

// Chi-square quantile of `dof` degrees of freedom at the one-sided normal quantile z
// (Wilson-Hilferty: within 1 % of the exact value from dof 3 on at z ~ 3).
template <typename Scalar>
Scalar chi_square_bound(Scalar dof, Scalar z) {
  const Scalar c = Scalar(2) / (Scalar(9) * dof);
  const Scalar t = Scalar(1) - c + z * std::sqrt(c);
  return dof * t * t * t;
}

// NIS of m <= 2 scalar innovations v[i] with measurement rows h[i] and variances r[i] against
// a state covariance p: v^T (H p H^T + R)^-1 v, the estimators' monitor input (the saturating
// smoother: raw residuals and variances; the linear smoother: whitened ones, r = 1). 0 with
// *dof = 0 when it cannot be formed.
template <typename Scalar, int N>
Scalar innovation_nis(const Scalar* v, const Eigen::Matrix<Scalar, 1, N>* h, const Scalar* r, int m,
                      const Eigen::Matrix<Scalar, N, N>& p, int* dof) {
  *dof = 0;
  if (m == 0) return Scalar(0);
  const Scalar tiny = std::numeric_limits<Scalar>::min();
  if (m == 1) {
    const Scalar s00 = h[0].dot(p * h[0].transpose()) + r[0];
    if (!(s00 > tiny)) return Scalar(0);
    *dof = 1;
    return v[0] * v[0] / s00;
  }
  const Scalar s00 = h[0].dot(p * h[0].transpose()) + r[0];
  const Scalar s11 = h[1].dot(p * h[1].transpose()) + r[1];
  const Scalar s01 = h[0].dot(p * h[1].transpose());
  const Scalar det = s00 * s11 - s01 * s01;
  if (!(det > tiny) || !(s00 > tiny)) return Scalar(0);
  *dof = 2;
  return (s11 * v[0] * v[0] - Scalar(2) * s01 * v[0] * v[1] + s00 * v[1] * v[1]) / det;
}

// One step's evidence: the NIS and its degrees of freedom, the lag-0 beta and the signals of
// the kinematic checks.
template <typename Scalar>
struct MonitorInput {
  Scalar nis{0};
  int dof{0};
  Scalar beta_rad{0};                  // the estimate at lag 0
  Scalar estimated_yaw_rate_radps{0};  // its yaw rate (the rear slip angle's)
  Scalar yaw_rate_radps{0};        // the kinematic rate's: measured when valid, else the estimate's
  Scalar lateral_accel_mps2{0};    // measured a_y over the accelerometer gain, 0 when invalid
  bool lateral_accel_valid{true};  // false: a_y was rejected (the friction gate's hold waits)
  Scalar speed_mps{0};
};

// A step's evidence from its gated sample and lag-0 estimate (beta, yaw rate), with the NIS and
// its degrees of freedom: the kinematic rate uses the measured yaw rate where valid (else the
// estimate's) and the measured a_y over the accelerometer gain where valid (else 0).
template <typename Scalar>
MonitorInput<Scalar> monitor_input(const GatedSample<Scalar>& gs, Scalar beta_rad,
                                   Scalar yaw_rate_radps, Scalar nis, int dof,
                                   Scalar lateral_accel_gain = Scalar(1)) {
  MonitorInput<Scalar> in;
  in.nis = nis;
  in.dof = dof;
  in.beta_rad = beta_rad;
  in.estimated_yaw_rate_radps = yaw_rate_radps;
  in.yaw_rate_radps = gs.use_yaw_rate ? gs.sample.yaw_rate_radps : yaw_rate_radps;
  in.lateral_accel_mps2 =
      gs.use_lateral_accel ? gs.sample.lateral_accel_mps2 / lateral_accel_gain : Scalar(0);
  in.lateral_accel_valid = gs.use_lateral_accel;
  in.speed_mps = gs.sample.speed_mps;
  return in;
}

template <typename Scalar>
struct MonitorVerdict {
  bool mismatch{false};
  Scalar sigma_inflation{1};  // sigma_beta factor (1: consistent)
  Scalar sigma_floor_rad{0};  // lower bound of sigma_beta (0: consistent)
  Scalar model_sigma_rad{0};  // the model band, added in quadrature on every step
  Scalar nis_window{0};
  Scalar nis_dof{0};
  Scalar nis_bound{0};
};

// sigma_beta after the verdict: the model's sigma inflated, then floored, then the model band
// added in quadrature.
template <typename Scalar>
Scalar monitored_sigma(Scalar sigma, Scalar inflation, Scalar floor_rad, Scalar model_sigma_rad) {
  const Scalar sd = sigma * inflation;
  return std::sqrt(sd * sd + floor_rad * floor_rad + model_sigma_rad * model_sigma_rad);
}

template <typename Scalar>
Scalar monitored_sigma(Scalar sigma, const MonitorVerdict<Scalar>& v) {
  return monitored_sigma(sigma, v.sigma_inflation, v.sigma_floor_rad, v.model_sigma_rad);
}

namespace detail {
// The window's sums, however they were formed.
template <typename Scalar>
struct MonitorSums {
  Scalar nis{0};
  Scalar dof{0};
  Scalar kinematic_rad{0};      // sum dt (a_y/(gain u) - r) over the steps after the oldest
  Scalar kinematic_abs_rad{0};  // sum dt |a_y/(gain u)| over the same steps
  Scalar lateral_rad{0};        // sum dt a_y/(gain u) over the same steps (its sign: the turn's)
  Scalar oldest_beta_rad{0};
  bool has_oldest{false};         // more than one step in the window (the drift gate has a span)
  bool friction_exceeded{false};  // this step or one of the last friction_hold_samples
};

// sigma_beta's lower bound on a mismatched step: the model's own band is not trusted.
template <typename Scalar>
Scalar mismatch_sigma_floor(const ConsistencyMonitorConfig<Scalar>& mc, Scalar beta_rad) {
  return std::fmax(mc.mismatch_sigma_floor_rad, mc.mismatch_sigma_fraction * std::fabs(beta_rad));
}

// The friction gate's memory: steps left in the hold after the last step over the limit.
template <typename Scalar>
class FrictionHold {
 public:
  void reset() { left_ = 0; }

  // True when this step's |a_y| (over the gain) is over the limit or was within the hold. A step
  // without a valid a_y says nothing about the friction used: a hold neither ends nor counts
  // down there (a dropped a_y frame at the limit must not make beta usable).
  bool step(const ConsistencyMonitorConfig<Scalar>& mc, Scalar lateral_accel_mps2,
            bool lateral_accel_valid) {
    if (!(mc.friction_mu > Scalar(0))) return false;
    if (!lateral_accel_valid) return left_ > 0;
    const Scalar limit = mc.friction_utilisation * mc.friction_mu * Scalar(kStandardGravityMps2);
    if (std::fabs(lateral_accel_mps2) > limit) {
      left_ = mc.friction_hold_samples;
      return true;
    }
    if (left_ > 0) {
      --left_;
      return true;
    }
    return false;
  }

 private:
  int left_{0};
};

// The verdict of the rules in the header from the window's sums and this step's input.
template <typename Scalar>
MonitorVerdict<Scalar> judge(const ConsistencyMonitorConfig<Scalar>& mc,
                             const MonitorInput<Scalar>& in, const MonitorSums<Scalar>& w,
                             Scalar lr_m) {
  const Scalar beta = in.beta_rad;
  const Scalar u = in.speed_mps;
  const Scalar ay = in.lateral_accel_mps2;
  MonitorVerdict<Scalar> v;
  v.nis_window = w.nis;
  v.nis_dof = w.dof;
  Scalar inflation = Scalar(1);
  Scalar floor_rad = Scalar(0);
  bool mismatch = false;
  if (w.dof > Scalar(0)) {
    v.nis_bound = chi_square_bound(w.dof, mc.nis_z);
    if (w.nis > v.nis_bound) {
      mismatch = true;
      inflation = std::sqrt(w.nis / w.dof);
    }
  }
  const Scalar rear_slip = -beta + lr_m * in.estimated_yaw_rate_radps / u;
  const Scalar bound = mc.beta_bound_base_rad +
                       mc.beta_bound_per_g_rad * std::fabs(ay) / Scalar(kStandardGravityMps2);
  if (std::fabs(rear_slip) > bound) {
    mismatch = true;
    floor_rad = std::fmax(floor_rad, std::fabs(rear_slip) - bound);
  }
  if (w.has_oldest) {
    const Scalar drift = (beta - w.oldest_beta_rad) - w.kinematic_rad;
    const Scalar fraction =
        drift * w.lateral_rad > Scalar(0) ? mc.beta_drift_fraction_outward : mc.beta_drift_fraction;
    const Scalar allowed = mc.beta_drift_margin_rad + fraction * w.kinematic_abs_rad;
    if (std::fabs(drift) > allowed) {
      mismatch = true;
      floor_rad = std::fmax(floor_rad, std::fabs(drift));
    }
  }
  if (w.friction_exceeded) mismatch = true;
  if (mismatch) floor_rad = std::fmax(floor_rad, mismatch_sigma_floor(mc, beta));
  v.mismatch = mismatch;
  v.sigma_inflation = inflation;
  v.sigma_floor_rad = floor_rad;
  const Scalar band = mc.model_sigma_rear_slip_fraction * rear_slip;
  v.model_sigma_rad = std::sqrt(mc.model_sigma_base_rad * mc.model_sigma_base_rad + band * band);
  return v;
}

// A monitor window longer than the ring that holds it (a ring of fewer cells than
// kMonitorCapacity, as a RAM-bound image builds) is a configuration error, not a shorter window.
template <typename Ring, typename Scalar>
ParamCheck check_ring_capacity(const ConsistencyMonitorConfig<Scalar>& mc) {
  if (mc.enabled && mc.nis_window_samples > Ring::kCapacity) {
    return {"nis_window_samples", "exceeds the monitor ring's capacity in this build"};
  }
  return {};
}

constexpr int ceil_log2(int n) {
  return n <= 1 ? 0 : 1 + ceil_log2((n + 1) / 2);
}
}  // namespace detail

// The monitor that re-sums its ring every step, oldest first, in Scalar (O(window) a step; the
// batch's, which runs offline, and the tests' reference for the running sums below).
template <typename Scalar, int Capacity = kMonitorCapacity>
class ConsistencyMonitor {
  static_assert(Capacity >= 1 && Capacity <= kMonitorCapacity, "ring capacity is bounded");

 public:
  static constexpr int kCapacity = Capacity;  // the longest NIS window it holds

  void reset() {
    head_ = 0;
    filled_ = 0;
    friction_.reset();
  }

  // Records one fused step and judges the window. dt_s: the sample period; lr_m: CoG to rear
  // axle. mc must have been validated (nis_window_samples <= Capacity).
  MonitorVerdict<Scalar> step(const ConsistencyMonitorConfig<Scalar>& mc,
                              const MonitorInput<Scalar>& in, Scalar dt_s, Scalar lr_m) {
    const Scalar u = in.speed_mps;
    const Scalar ay = in.lateral_accel_mps2;
    Cell c;
    c.nis = std::isfinite(in.nis) ? in.nis : Scalar(0);
    c.dof = in.dof;
    c.beta_rad = in.beta_rad;
    c.kinematic_rate_radps = ay / u - in.yaw_rate_radps;
    c.kinematic_abs_radps = std::fabs(ay / u);
    c.lateral_radps = ay / u;
    const int cap = mc.nis_window_samples;
    ring_[head_] = c;
    head_ = (head_ + 1) % cap;
    if (filled_ < cap) ++filled_;
    // Sums over the window, oldest first (recomputed: no drift of a running sum).
    detail::MonitorSums<Scalar> w;
    const int oldest = (head_ - filled_ + cap) % cap;
    for (int k = 0; k < filled_; ++k) {
      const Cell& m = ring_[(oldest + k) % cap];
      w.nis += m.nis;
      w.dof += Scalar(m.dof);
      // beta_now - beta_oldest integrates the rates of the steps after the oldest.
      if (k > 0) {
        w.kinematic_rad += dt_s * m.kinematic_rate_radps;
        w.kinematic_abs_rad += dt_s * m.kinematic_abs_radps;
        w.lateral_rad += dt_s * m.lateral_radps;
      }
    }
    w.oldest_beta_rad = ring_[oldest].beta_rad;
    w.has_oldest = filled_ > 1;
    w.friction_exceeded = friction_.step(mc, ay, in.lateral_accel_valid);
    return detail::judge(mc, in, w, lr_m);
  }

 private:
  struct Cell {
    Scalar nis{0};
    int dof{0};
    Scalar beta_rad{0};
    Scalar kinematic_rate_radps{0};  // a_y/(gain u) - r
    Scalar kinematic_abs_radps{0};   // |a_y/(gain u)|
    Scalar lateral_radps{0};         // a_y/(gain u)
  };

  Cell ring_[static_cast<std::size_t>(Capacity)]{};
  int head_{0};
  int filled_{0};
  detail::FrictionHold<Scalar> friction_{};
};

// The same rules with the window's sums kept as running sums in fixed point: O(1) a step, the
// worst step too (the monitor of every stepped estimator: the fixed-lag smoother, the Kalman
// filter, the saturating smoother and so the blend; re-summing a full window of 100 cells cost
// ~2,500 instructions a step on the M4F: the KF's and the saturating smoother's worst steps in
// scripts/step-cost, 25 Dec 2026). Integer sums are exact: the new
// cell is added, the evicted one subtracted, and nothing drifts, so no periodic re-sum is needed.
// Each cell is quantised once: NIS in 2^-8, the step's kinematic increments dt (a_y/(gain u) - r),
// dt |a_y/(gain u)| and dt a_y/(gain u) in 2^-24 rad (the window's sums are off by at most window/2
// units: 0.2 in NIS, 3e-6 rad at 100 samples; 0.8 and 1.2e-5 rad at 400), and clamped so that
// Capacity cells cannot overflow int32. The clamp follows Capacity, not the window in use: at
// Capacity 100 (the fixed-lag smoother's) a cell's NIS at 32,768 and an increment at 0.5 rad; at
// Capacity 400 (the Kalman filter's and the saturating smoother's, whose window may be set up to
// 400) 8,192 and 0.125 rad. One clamped NIS cell exceeds the chi-square bound of any window
// (below 1,800 at 400 samples of 4 dof), so a clamped step is always flagged and only the NIS
// rule's sigma inflation saturates (after a yaw-rate spike it is smaller than the re-summed one for
// as long as the cell stays in the window; the mismatch floor still applies). An increment of 0.125
// rad in one step needs |a_y/u - r| >= 12.5 rad/s at 100 Hz: beyond any physical step.
template <typename Scalar, int Capacity>
class RunningConsistencyMonitor {
  static_assert(Capacity >= 1 && Capacity <= kMonitorCapacity, "ring capacity is bounded");

 public:
  static constexpr int kCapacity = Capacity;  // the longest NIS window it holds
  static constexpr Scalar kNisUnit = Scalar(1) / Scalar(256);
  static constexpr Scalar kRadUnit = Scalar(1) / Scalar(16777216);  // 2^-24 rad
  // A power of two (exact in float) with Capacity * kCellMax <= 2^30.
  static constexpr std::int32_t kCellMax = std::int32_t{1} << (30 - detail::ceil_log2(Capacity));

  void reset() {
    head_ = 0;
    filled_ = 0;
    nis_q8_ = 0;
    dof_ = 0;
    kinematic_q24_ = 0;
    kinematic_abs_q24_ = 0;
    lateral_q24_ = 0;
    friction_.reset();
  }

  // As ConsistencyMonitor::step.
  MonitorVerdict<Scalar> step(const ConsistencyMonitorConfig<Scalar>& mc,
                              const MonitorInput<Scalar>& in, Scalar dt_s, Scalar lr_m) {
    const Scalar u = in.speed_mps;
    const Scalar ay = in.lateral_accel_mps2;
    const Scalar nis = std::isfinite(in.nis) ? in.nis : Scalar(0);
    Cell c;
    c.nis_q8 = quantise_non_negative(nis / kNisUnit);
    c.dof = static_cast<std::int8_t>(in.dof);
    c.beta_rad = in.beta_rad;
    c.kinematic_q24 = quantise(dt_s * (ay / u - in.yaw_rate_radps) / kRadUnit);
    c.kinematic_abs_q24 = quantise_non_negative(dt_s * std::fabs(ay / u) / kRadUnit);
    c.lateral_q24 = quantise(dt_s * (ay / u) / kRadUnit);
    // Validated configs give 1..Capacity; a window changed without reset() restarts the sums.
    const int cap = mc.nis_window_samples < 1          ? 1
                    : mc.nis_window_samples > Capacity ? Capacity
                                                       : mc.nis_window_samples;
    if (cap != cap_) {
      reset();
      cap_ = cap;
    }
    if (filled_ == cap) {  // the oldest leaves the window
      const Cell& e = ring_[head_];
      nis_q8_ -= e.nis_q8;
      dof_ -= e.dof;
      kinematic_q24_ -= e.kinematic_q24;
      kinematic_abs_q24_ -= e.kinematic_abs_q24;
      lateral_q24_ -= e.lateral_q24;
    } else {
      ++filled_;
    }
    ring_[head_] = c;
    head_ = head_ + 1 == cap ? 0 : head_ + 1;
    nis_q8_ += c.nis_q8;
    dof_ += c.dof;
    kinematic_q24_ += c.kinematic_q24;
    kinematic_abs_q24_ += c.kinematic_abs_q24;
    lateral_q24_ += c.lateral_q24;
    // beta_now - beta_oldest integrates the rates of the steps after the oldest.
    const int oldest = head_ - filled_;
    const Cell& o = ring_[oldest < 0 ? oldest + cap : oldest];
    detail::MonitorSums<Scalar> w;
    w.nis = Scalar(nis_q8_) * kNisUnit;
    w.dof = Scalar(dof_);
    w.kinematic_rad = Scalar(kinematic_q24_ - o.kinematic_q24) * kRadUnit;
    w.kinematic_abs_rad = Scalar(kinematic_abs_q24_ - o.kinematic_abs_q24) * kRadUnit;
    w.lateral_rad = Scalar(lateral_q24_ - o.lateral_q24) * kRadUnit;
    w.oldest_beta_rad = o.beta_rad;
    w.has_oldest = filled_ > 1;
    w.friction_exceeded = friction_.step(mc, ay, in.lateral_accel_valid);
    return detail::judge(mc, in, w, lr_m);
  }

 private:
  // Rounded to the nearest unit, clamped to [0, kCellMax] (NaN: 0; a NIS is >= 0 but for
  // rounding).
  static std::int32_t quantise_non_negative(Scalar units) {
    if (!(units > Scalar(0))) return 0;
    if (units >= Scalar(kCellMax)) return kCellMax;
    return static_cast<std::int32_t>(units + Scalar(0.5));
  }

  // Rounded to the nearest unit, clamped to +-kCellMax (NaN: 0).
  static std::int32_t quantise(Scalar units) {
    const Scalar max = Scalar(kCellMax);
    if (!(units > -max && units < max)) {  // out of range, or NaN
      if (units >= max) return kCellMax;
      return units <= -max ? -kCellMax : 0;
    }
    return static_cast<std::int32_t>(units + (units >= Scalar(0) ? Scalar(0.5) : Scalar(-0.5)));
  }

  struct Cell {
    std::int32_t nis_q8{0};             // 2^-8
    std::int32_t kinematic_q24{0};      // 2^-24 rad: dt (a_y/(gain u) - r)
    std::int32_t kinematic_abs_q24{0};  // 2^-24 rad: dt |a_y/(gain u)|
    std::int32_t lateral_q24{0};        // 2^-24 rad: dt a_y/(gain u)
    Scalar beta_rad{0};
    std::int8_t dof{0};
  };

  Cell ring_[static_cast<std::size_t>(Capacity)]{};
  int head_{0};
  int filled_{0};
  int cap_{0};  // the window the sums were built for
  std::int32_t nis_q8_{0};
  std::int32_t dof_{0};
  std::int32_t kinematic_q24_{0};
  std::int32_t kinematic_abs_q24_{0};
  std::int32_t lateral_q24_{0};
  detail::FrictionHold<Scalar> friction_{};
};

}  // namespace sideslip::core
