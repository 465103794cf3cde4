// Fixed-lag smoother with a slowly varying lateral-acceleration offset:
// state x_k = [beta_k, r_k, b_k] where b (m/s^2) is what body roll and road
// bank add to the accelerometer (g sin(phi)), modelled as a random walk.
//   beta, r dynamics: as bicycle_model.hpp (sigma_beta, sigma_r)
//   offset dynamics:  b_k - b_{k-1}                       (sigma_b per sample)
//   yaw rate:         r_meas - r_k                        (sigma_yaw)
//   lateral accel:    a_meas - (h [beta r]^T + Cf/m delta + b_k)  (sigma_ay)
//   first state:      [0, 0, 0] with sigmas (initial_prior, initial_prior, sigma_b0)
// The model policy of the one fixed-lag window (fixed_lag_window.hpp) on 3x3 blocks: its
// exact marginalisation is FixedLagSmoother's `marginal` mode (lag 0 equals the batch
// solution of all samples so far; PriorMode::kPaper is not offered). The factor rows are
// bicycle_model.hpp's, with the offset's column appended; the offset is the third state
// (FixedLagWindow::state_at_lag). It carries the consistency monitor of the two-state smoother
// (fixed_lag_smoother.hpp) with the same rules and values (ConsistencyMonitorConfig's defaults,
// chosen for fgls, not on this smoother): the NIS of the newest sample's yaw-rate and a_y
// innovations (the offset's column included) against the previous solve's prediction, and the
// kinematic and friction gates on lag 0 (on the a_y reading, as fgls's).
// Fixed capacities, no heap, no exceptions; statuses as status.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/fixed_lag_window.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

template <typename Scalar>
struct OffsetNoise {
  Scalar offset_walk_mps2{Scalar(1e-3)};    // sigma of b_k - b_{k-1}
  Scalar offset_initial_mps2{Scalar(1.0)};  // sigma of the prior on b_0
};

template <typename Scalar>
ParamCheck validate(const OffsetNoise<Scalar>& n) {
  if (!detail::sigma_ok(n.offset_walk_mps2)) return {"offset_walk_mps2", "must be in [1e-9, 1e8)"};
  if (!detail::sigma_ok(n.offset_initial_mps2)) {
    return {"offset_initial_mps2", "must be in [1e-9, 1e8)"};
  }
  return {};
}

// The offset's noise and the consistency monitor's settings (enabled = false: no monitor). A
// bare OffsetNoise converts, with the monitor's defaults.
template <typename Scalar>
struct OffsetSettings {
  OffsetSettings() = default;
  OffsetSettings(const OffsetNoise<Scalar>& n) : offset(n) {}  // NOLINT: implicit on purpose
  OffsetNoise<Scalar> offset{};
  ConsistencyMonitorConfig<Scalar> monitor{};
};

template <typename ScalarT>
struct OffsetWindowModel
    : private detail::LinearMonitorState<
          ScalarT, true, RunningConsistencyMonitor<ScalarT, kLinearMonitorCapacity>> {
 private:
  using MonitorBase =
      detail::LinearMonitorState<ScalarT, true,
                                 RunningConsistencyMonitor<ScalarT, kLinearMonitorCapacity>>;

 public:
  using Scalar = ScalarT;
  static constexpr int kN = 3;
  static constexpr bool kPaperPrior = false;
  using Settings = OffsetSettings<Scalar>;
  static constexpr bool kRelinearise = false;  // linear: terms built once, kept
  static constexpr bool kLinearMonitorHooks = true;
  using Kept = WindowTerms<Scalar, kN>;
  using Output = SmootherOutput<Scalar>;
  using Mat = Eigen::Matrix<Scalar, 3, 3>;
  using Vec = Eigen::Matrix<Scalar, 3, 1>;

  static ParamCheck validate(const Settings& settings) {
    const ParamCheck c = core::validate(settings.offset);
    if (!c.ok()) return c;
    const int n = settings.monitor.nis_window_samples;
    if (n < 1 || n > kLinearMonitorCapacity) {
      return {"nis_window_samples", "must be in 1..100 for the linear smoother"};
    }
    return core::validate(settings.monitor);
  }

  void configure(const EstimatorConfig<Scalar>& cfg, const Settings& settings) {
    constants_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    on_ = settings.offset;
    this->configure_monitor(cfg, settings.monitor);
  }

  const ModelConstants<Scalar>& constants() const { return constants_; }

  // [beta, r]: the two-state model's J_next^T J_next; the offset's random walk beside it.
  Mat dynamics_info_next(const EstimatorConfig<Scalar>& cfg) const {
    const Scalar wo = Scalar(1) / on_.offset_walk_mps2;
    Mat m = Mat::Zero();
    m.template topLeftCorner<2, 2>() = core::dynamics_info_next(cfg.noise);
    m(2, 2) = wo * wo;
    return m;
  }

  Scalar initial_information(const EstimatorConfig<Scalar>& cfg, int state) const {
    if (state == 2) return Scalar(1) / (on_.offset_initial_mps2 * on_.offset_initial_mps2);
    return Scalar(1) / (cfg.noise.initial_prior * cfg.noise.initial_prior);
  }

  // Whitened rows linearised at x = 0 (the problem is linear): e = J x + e0. The [beta, r]
  // columns are bicycle_model.hpp's factors (7a-7d); the offset adds -w to the lateral-
  // acceleration row and the random walk (b_k - b_{k-1}) / sigma_b.
  WindowTerms<Scalar, 3> terms(const EstimatorConfig<Scalar>& cfg,
                               const GatedSample<Scalar>& gs) const {
    const Sample<Scalar>& s = gs.sample;
    const Vec2<Scalar> zero = zero_vec2<Scalar>();
    Mat meas_info = Mat::Zero();
    Vec meas_rhs = Vec::Zero();
    if (gs.use_yaw_rate) {
      Scalar e0;
      RowVec2<Scalar> j2;
      yaw_rate_factor(zero, s.yaw_rate_radps, cfg.noise.yaw_rate_meas_radps, &e0, &j2);
      const Vec j(j2(0), j2(1), Scalar(0));
      meas_info.noalias() += j * j.transpose();
      meas_rhs -= j * e0;
    }
    if (gs.use_lateral_accel) {
      Scalar e0;
      RowVec2<Scalar> j2;
      lateral_accel_factor(constants_, zero, s.lateral_accel_mps2, s.speed_mps,
                           s.steering_angle_rad, cfg.noise.lateral_accel_mps2, &e0, &j2);
      const Vec j(j2(0), j2(1), -Scalar(1) / cfg.noise.lateral_accel_mps2);
      meas_info.noalias() += j * j.transpose();
      meas_rhs -= j * e0;
    }
    Vec2<Scalar> e2;
    Mat2<Scalar> jp2;
    Mat2<Scalar> jn2;
    dynamics_factor(constants_, zero, zero, s.speed_mps, s.steering_angle_rad,
                    cfg.noise.beta_dynamics_rad, cfg.noise.yaw_rate_dynamics_radps, &e2, &jp2,
                    &jn2);
    const Scalar wo = Scalar(1) / on_.offset_walk_mps2;
    Mat jp = Mat::Zero();
    jp.template topLeftCorner<2, 2>() = jp2;
    jp(2, 2) = -wo;
    Mat jn = Mat::Zero();
    jn.template topLeftCorner<2, 2>() = jn2;
    jn(2, 2) = wo;
    const Vec e0(e2(0), e2(1), Scalar(0));
    Mat dyn_info_prev;
    Mat dyn_cross;
    Vec dyn_rhs_prev;
    Vec dyn_rhs_next;
    dyn_info_prev.noalias() = jp.transpose() * jp;
    dyn_cross.noalias() = jn.transpose() * jp;
    dyn_rhs_prev.noalias() = -(jp.transpose() * e0);
    dyn_rhs_next.noalias() = -(jn.transpose() * e0);
    WindowTerms<Scalar, 3> w;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j <= i; ++j) {
        w.own[LdltCell<Scalar, 3>::at(i, j)] = meas_info(i, j) + dyn_info_prev(i, j);
      }
      w.own_rhs[i] = meas_rhs(i) + dyn_rhs_prev(i);
      for (int j = 0; j < 3; ++j) w.cross[i][j] = dyn_cross(i, j);
      w.next_rhs[i] = dyn_rhs_next(i);
    }
    return w;
  }

  // ---- Monitor hooks of the window (the two-state smoother's, fixed_lag_smoother.hpp).
  using MonitorBase::begin_step;
  using MonitorBase::readout_sigma;
  using MonitorBase::reset_monitor;

  // NIS of the sample's yaw-rate and a_y innovations against the predicted state x with
  // covariance p, the offset's column included: e^T (J p J^T + I)^-1 e with the whitened
  // residuals e and Jacobians J of terms() at x. 0 with *dof = 0 when it cannot be formed.
  Scalar innovation_nis(const EstimatorConfig<Scalar>& cfg, const GatedSample<Scalar>& gs,
                        const Vec& x, const Mat& p, int* dof) const {
    *dof = 0;
    if (!this->config.enabled) return Scalar(0);
    Scalar e[2] = {Scalar(0), Scalar(0)};
    Eigen::Matrix<Scalar, 1, 3> j[2] = {Eigen::Matrix<Scalar, 1, 3>::Zero(),
                                        Eigen::Matrix<Scalar, 1, 3>::Zero()};
    const Vec2<Scalar> x2(x(0), x(1));
    int m = 0;
    RowVec2<Scalar> j2;
    if (gs.use_yaw_rate) {
      yaw_rate_factor(x2, gs.sample.yaw_rate_radps, cfg.noise.yaw_rate_meas_radps, &e[m], &j2);
      j[m] << j2(0), j2(1), Scalar(0);
      ++m;
    }
    if (gs.use_lateral_accel) {
      lateral_accel_factor(constants_, x2, gs.sample.lateral_accel_mps2, gs.sample.speed_mps,
                           gs.sample.steering_angle_rad, cfg.noise.lateral_accel_mps2, &e[m], &j2);
      const Scalar w = Scalar(1) / cfg.noise.lateral_accel_mps2;
      e[m] -= w * x(2);  // the offset's share of the reading
      j[m] << j2(0), j2(1), -w;
      ++m;
    }
    const Scalar unit[2] = {Scalar(1), Scalar(1)};  // whitened: R = I
    return core::innovation_nis(e, j, unit, m, p, dof);
  }

  // The verdict on a successful step. The gates see the a_y reading, as the two-state
  // smoother's do (their thresholds were chosen on it): the reading minus the estimated offset
  // made them flag 64 % of the Stanford lap's samples (12 % with the reading; fgls 12.5 %),
  // since the offset state also absorbs what the linear model misses.
  void monitor(const GatedSample<Scalar>& gs, Scalar nis, int dof, const Vec& x_newest,
               Output* out) {
    if (!this->config.enabled) return;
    this->judge(monitor_input(gs, x_newest(0), x_newest(1), nis, dof), &out->status);
  }

 private:
  ModelConstants<Scalar> constants_{};
  OffsetNoise<Scalar> on_{};
};

// Window of WindowLength samples (the capacity; configure() may choose a shorter one).
template <typename Scalar, std::size_t WindowLength = 5>
using OffsetFixedLagSmoother = FixedLagWindow<OffsetWindowModel<Scalar>, WindowLength>;

}  // namespace sideslip::core
