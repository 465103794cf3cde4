// Fixed-lag smoother with a slowly varying lateral-acceleration offset:
// state x_k = [beta_k, r_k, b_k] where b (m/s^2) is what body roll and road
// bank add to the accelerometer (g sin(phi)), modelled as a random walk.
//   beta, r dynamics: as bicycle_model.hpp (sigma_beta, sigma_r)
//   offset dynamics:  b_k - b_{k-1}                       (sigma_b per sample)
//   yaw rate:         r_meas - r_k                        (sigma_yaw)
//   lateral accel:    a_meas - (h [beta r]^T + Cf/m delta + b_k)  (sigma_ay)
//   first state:      [0, 0, 0] with sigmas (initial_prior, initial_prior, sigma_b0)
// The window and the exact marginalisation of the state leaving it are those
// of FixedLagSmoother's `marginal` mode (lag 0 equals the batch solution of
// all samples so far), on 3x3 blocks of the same block LDL^T solver (block_ldlt.hpp).
// The factor rows are bicycle_model.hpp's, with the offset's column appended.
// Fixed capacities, no heap, no exceptions; statuses as status.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Core>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/block_ldlt.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/input_gate.hpp"
#include "sideslip/core/status.hpp"

namespace sideslip::core {

template <typename Scalar>
struct OffsetNoise {
  Scalar offset_walk_mps2{Scalar(1e-3)};    // sigma of b_k - b_{k-1}
  Scalar offset_initial_mps2{Scalar(1.0)};  // sigma of the prior on b_0
};

template <typename Scalar>
ParamCheck validate(const OffsetNoise<Scalar>& n) {
  if (!detail::sigma_ok(n.offset_walk_mps2)) return {"offset_walk_mps2", "must be finite and > 0"};
  if (!detail::sigma_ok(n.offset_initial_mps2)) {
    return {"offset_initial_mps2", "must be finite and > 0"};
  }
  return {};
}

template <typename Scalar>
struct OffsetEstimate {
  Estimate<Scalar> estimate{};
  Scalar lateral_accel_offset_mps2{0};
};

template <typename Scalar>
struct OffsetSmootherOutput {
  Status status{kStatusNoEstimate};
  std::size_t window_samples{0};
};

template <typename Scalar, std::size_t WindowLength = 5>
class OffsetFixedLagSmoother {
  static_assert(WindowLength >= 1 && WindowLength <= 64, "window capacity is bounded");

 public:
  static constexpr int kN = 3;
  static constexpr std::size_t kBlocks = WindowLength + 1;
  using Mat = Eigen::Matrix<Scalar, 3, 3>;
  using Vec = Eigen::Matrix<Scalar, 3, 1>;

  Status configure(const EstimatorConfig<Scalar>& cfg, const OffsetNoise<Scalar>& on) {
    check_ = validate(cfg);
    if (check_.ok()) check_ = validate(on);
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    on_ = on;
    model_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    const Scalar wb = Scalar(1) / cfg.noise.beta_dynamics_rad;
    const Scalar wr = Scalar(1) / cfg.noise.yaw_rate_dynamics_radps;
    const Scalar wo = Scalar(1) / on.offset_walk_mps2;
    dyn_info_next_.setZero();
    dyn_info_next_(0, 0) = wb * wb;
    dyn_info_next_(1, 1) = wr * wr;
    dyn_info_next_(2, 2) = wo * wo;
    reset();
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }

  void reset() {
    gate_.reset();
    restart_window();
  }

  OffsetSmootherOutput<Scalar> step(const Sample<Scalar>& in) {
    OffsetSmootherOutput<Scalar> out;
    if (!configured_) {
      out.status = kStatusInvalidConfig | kStatusNoEstimate;
      return out;
    }
    const GatedSample<Scalar> gs = gate_.gate(cfg_.limits, in);
    out.status = gs.status;
    if (!gs.fuse) {
      restart_window();
      kinematic_.estimate = low_speed_estimate(model_, gs);
      return out;
    }
    if (count_ == WindowLength) slide();
    terms_[index(count_)] = terms(gs);
    ++count_;
    if (!solve()) {
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      terms_[index(0)] = terms(gs);
      count_ = 1;
      if (!solve()) {
        restart_window();
        out.status |= kStatusNoEstimate;
        return out;
      }
    }
    if (count_ < WindowLength) out.status |= kStatusWarmingUp;
    out.window_samples = count_;
    return out;
  }

  // After a step: the estimate `lag` samples back (false if not in the window); with the
  // window empty, lag 0 is the low-speed estimate (FixedLagSmoother::estimate_at_lag).
  bool estimate_at_lag(std::size_t lag, OffsetEstimate<Scalar>* e) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      *e = kinematic_;
      return true;
    }
    if (lag >= count_) return false;
    const std::size_t b = count_ - 1 - lag;
    e->estimate.state.beta_rad = x_[b](0);
    e->estimate.state.yaw_rate_radps = x_[b](1);
    e->estimate.beta_sigma_rad = std::sqrt(cov_[b](0, 0));
    e->lateral_accel_offset_mps2 = x_[b](2);
    return true;
  }

 private:
  struct Terms {
    Mat meas_info;
    Vec meas_rhs;
    Mat dyn_info_prev;  // J_prev^T J_prev
    Mat dyn_cross;      // J_next^T J_prev: block (k+1, k)
    Vec dyn_rhs_prev;
    Vec dyn_rhs_next;
  };

  std::size_t index(std::size_t k) const { return (head_ + k) % WindowLength; }

  // Whitened rows linearised at x = 0 (the problem is linear): e = J x + e0. The [beta, r]
  // columns are bicycle_model.hpp's factors (7a-7d); the offset adds -w to the lateral-
  // acceleration row and the random walk (b_k - b_{k-1}) / sigma_b.
  Terms terms(const GatedSample<Scalar>& gs) const {
    const Sample<Scalar>& s = gs.sample;
    const Vec2<Scalar> zero = zero_vec2<Scalar>();
    Terms t;
    t.meas_info.setZero();
    t.meas_rhs.setZero();
    if (gs.use_yaw_rate) {
      Scalar e0;
      RowVec2<Scalar> j2;
      yaw_rate_factor(zero, s.yaw_rate_radps, cfg_.noise.yaw_rate_meas_radps, &e0, &j2);
      const Vec j(j2(0), j2(1), Scalar(0));
      t.meas_info.noalias() += j * j.transpose();
      t.meas_rhs -= j * e0;
    }
    if (gs.use_lateral_accel) {
      Scalar e0;
      RowVec2<Scalar> j2;
      lateral_accel_factor(model_, zero, s.lateral_accel_mps2, s.speed_mps, s.steering_angle_rad,
                           cfg_.noise.lateral_accel_mps2, &e0, &j2);
      const Vec j(j2(0), j2(1), -Scalar(1) / cfg_.noise.lateral_accel_mps2);
      t.meas_info.noalias() += j * j.transpose();
      t.meas_rhs -= j * e0;
    }
    Vec2<Scalar> e2;
    Mat2<Scalar> jp2;
    Mat2<Scalar> jn2;
    dynamics_factor(model_, zero, zero, s.speed_mps, s.steering_angle_rad,
                    cfg_.noise.beta_dynamics_rad, cfg_.noise.yaw_rate_dynamics_radps, &e2, &jp2,
                    &jn2);
    const Scalar wo = Scalar(1) / on_.offset_walk_mps2;
    Mat jp = Mat::Zero();
    jp.template topLeftCorner<2, 2>() = jp2;
    jp(2, 2) = -wo;
    Mat jn = Mat::Zero();
    jn.template topLeftCorner<2, 2>() = jn2;
    jn(2, 2) = wo;
    const Vec e0(e2(0), e2(1), Scalar(0));
    t.dyn_info_prev.noalias() = jp.transpose() * jp;
    t.dyn_cross.noalias() = jn.transpose() * jp;
    t.dyn_rhs_prev.noalias() = -(jp.transpose() * e0);
    t.dyn_rhs_next.noalias() = -(jn.transpose() * e0);
    return t;
  }

  void restart_window() {
    count_ = 0;
    kinematic_ = {};  // readout while empty: zeros unless the step was low speed
    head_ = 0;
    const Scalar w = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior);
    const Scalar wo = Scalar(1) / (on_.offset_initial_mps2 * on_.offset_initial_mps2);
    prior_info_.setZero();
    prior_info_(0, 0) = w;
    prior_info_(1, 1) = w;
    prior_info_(2, 2) = wo;
    prior_rhs_.setZero();
    for (std::size_t b = 0; b < kBlocks; ++b) {
      x_[b].setZero();
      cov_[b].setZero();
    }
  }

  // Marginalise the oldest state (Schur complement) into the prior on the next: the
  // elimination of block 0 and the Schur step of block 1 (block_ldlt.hpp).
  void slide() {
    const Terms& t0 = terms_[index(0)];
    const Mat a00 = prior_info_ + (t0.meas_info + t0.dyn_info_prev);
    const Vec g0 = prior_rhs_ + (t0.meas_rhs + t0.dyn_rhs_prev);
    LdltCell<Scalar, 3> c0;
    if (!ldlt_forward_first(a00, g0, &c0)) {
      restart_window();
      return;
    }
    Scalar p[LdltCell<Scalar, 3>::kPacked];
    Scalar y[3];
    ldlt_schur(&c0, dyn_info_next_, t0.dyn_cross, t0.dyn_rhs_next, p, y);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) prior_info_(i, j) = p[LdltCell<Scalar, 3>::at(i, j)];
      prior_rhs_(i) = y[i];
    }
    head_ = (head_ + 1) % WindowLength;
    --count_;
  }

  bool solve() {
    const std::size_t n = count_ + 1;
    Mat d[kBlocks];
    Mat s[kBlocks];
    Vec g[kBlocks];
    Vec x[kBlocks];
    Mat cov[kBlocks];
    for (std::size_t b = 0; b < kBlocks; ++b) {
      d[b].setZero();
      s[b].setZero();
      g[b].setZero();
      x[b].setZero();
      cov[b].setZero();
    }
    for (std::size_t b = 0; b < n; ++b) {
      if (b == 0) {
        d[b] = prior_info_;
        g[b] = prior_rhs_;
      } else {
        const Terms& tp = terms_[index(b - 1)];
        d[b] = dyn_info_next_;
        g[b] = tp.dyn_rhs_next;
        s[b - 1] = tp.dyn_cross;
      }
      if (b < count_) {
        const Terms& t = terms_[index(b)];
        d[b] += t.meas_info + t.dyn_info_prev;
        g[b] += t.meas_rhs + t.dyn_rhs_prev;
      }
    }
    LdltCell<Scalar, 3> cells[kBlocks];
    if (!ldlt_solve_chain(d, s, g, n, cells, x, cov)) return false;
    for (std::size_t b = 0; b < n; ++b) {
      x_[b] = x[b];
      cov_[b] = cov[b];
    }
    return true;
  }

  EstimatorConfig<Scalar> cfg_{};
  OffsetNoise<Scalar> on_{};
  ModelConstants<Scalar> model_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Mat dyn_info_next_{};
  Mat prior_info_{};
  Vec prior_rhs_{};
  Terms terms_[WindowLength]{};
  Vec x_[kBlocks]{};
  Mat cov_[kBlocks]{};
  OffsetEstimate<Scalar> kinematic_{};
  std::size_t head_{0};
  std::size_t count_{0};
  bool configured_{false};
};

}  // namespace sideslip::core
