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
// all samples so far), on 3x3 blocks: a generic-block-size block-tridiagonal
// Cholesky (BlockChain below) instead of the hand-written 2x2 one.
// Fixed capacities, no heap, no exceptions; statuses as status.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "sideslip/core/bicycle_model.hpp"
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

// Block-tridiagonal Cholesky on N x N blocks (generic size). H = L L^T with
//   L_0 L_0^T = D_0, B_{j-1} = S_{j-1} L_{j-1}^{-T}, L_j L_j^T = D_j - B_{j-1} B_{j-1}^T.
template <typename Scalar, int N, std::size_t Capacity>
class BlockChain {
 public:
  using Mat = Eigen::Matrix<Scalar, N, N>;
  using Vec = Eigen::Matrix<Scalar, N, 1>;

  // d[0..n), s[0..n-1) (s[j] = H(j+1, j)), g[0..n). Returns false on a non-positive pivot.
  bool solve(const Mat* d, const Mat* s, const Vec* g, std::size_t n, Vec* x, Mat* cov) {
    if (n == 0 || n > Capacity) return false;
    for (std::size_t j = 0; j < n; ++j) {
      Mat a = d[j];
      Vec r = g[j];
      if (j > 0) {
        // B_{j-1} = S_{j-1} L_{j-1}^{-T}  <=>  L_{j-1} B^T = S^T
        b_[j - 1] = l_[j - 1]
                        .template triangularView<Eigen::Lower>()
                        .solve(s[j - 1].transpose())
                        .transpose();
        a.noalias() -= b_[j - 1] * b_[j - 1].transpose();
        r.noalias() -= b_[j - 1] * y_[j - 1];
      }
      if (!factor(a, &l_[j])) return false;
      y_[j] = l_[j].template triangularView<Eigen::Lower>().solve(r);
    }
    // Back substitution L^T x = y.
    x[n - 1] = l_[n - 1].transpose().template triangularView<Eigen::Upper>().solve(y_[n - 1]);
    for (std::size_t k = n - 1; k > 0; --k) {
      const Vec r = y_[k - 1] - b_[k - 1].transpose() * x[k];
      x[k - 1] = l_[k - 1].transpose().template triangularView<Eigen::Upper>().solve(r);
    }
    // Marginal covariances: Sigma_j = (L_j L_j^T)^{-1} + G_j^T Sigma_{j+1} G_j, G_j = B_j L_j^{-1}.
    cov[n - 1] = inverse(l_[n - 1]);
    for (std::size_t k = n - 1; k > 0; --k) {
      const Mat linv = l_[k - 1].template triangularView<Eigen::Lower>().solve(Mat::Identity());
      const Mat gk = b_[k - 1] * linv;
      cov[k - 1] = inverse(l_[k - 1]) + gk.transpose() * cov[k] * gk;
    }
    return true;
  }

 private:
  // Lower Cholesky written out so that a pivot below epsilon times its
  // diagonal is reported rather than silently accepted.
  static bool factor(const Mat& a, Mat* l) {
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    l->setZero();
    for (int j = 0; j < N; ++j) {
      Scalar p = a(j, j);
      for (int k = 0; k < j; ++k) p -= (*l)(j, k) * (*l)(j, k);
      if (!(p > eps * a(j, j)) || !std::isfinite(p)) return false;
      const Scalar ljj = std::sqrt(p);
      (*l)(j, j) = ljj;
      for (int i = j + 1; i < N; ++i) {
        Scalar v = a(i, j);
        for (int k = 0; k < j; ++k) v -= (*l)(i, k) * (*l)(j, k);
        (*l)(i, j) = v / ljj;
      }
    }
    return true;
  }
  static Mat inverse(const Mat& l) {
    const Mat linv = l.template triangularView<Eigen::Lower>().solve(Mat::Identity());
    return linv.transpose() * linv;
  }

  Mat l_[Capacity]{};
  Mat b_[Capacity]{};
  Vec y_[Capacity]{};
};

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

  // After a step: the estimate `lag` samples back (false if not in the window).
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

  // Whitened rows linearised at x = 0 (the problem is linear): e = J x + e0.
  Terms terms(const GatedSample<Scalar>& gs) const {
    const Sample<Scalar>& s = gs.sample;
    Terms t;
    t.meas_info.setZero();
    t.meas_rhs.setZero();
    if (gs.use_yaw_rate) {
      const Scalar w = Scalar(1) / cfg_.noise.yaw_rate_meas_radps;
      Vec j = Vec::Zero();
      j(1) = -w;
      const Scalar e0 = w * s.yaw_rate_radps;
      t.meas_info.noalias() += j * j.transpose();
      t.meas_rhs -= j * e0;
    }
    if (gs.use_lateral_accel) {
      const Scalar w = Scalar(1) / cfg_.noise.lateral_accel_mps2;
      const RowVec2<Scalar> h = lateral_accel_row(model_, s.speed_mps);
      Vec j;
      j(0) = -w * h(0);
      j(1) = -w * h(1);
      j(2) = -w;
      const Scalar e0 =
          w * (s.lateral_accel_mps2 - model_.front_stiffness_over_mass * s.steering_angle_rad);
      t.meas_info.noalias() += j * j.transpose();
      t.meas_rhs -= j * e0;
    }
    const Transition<Scalar> tr = discrete_transition(model_, s.speed_mps);
    const Scalar wb = Scalar(1) / cfg_.noise.beta_dynamics_rad;
    const Scalar wr = Scalar(1) / cfg_.noise.yaw_rate_dynamics_radps;
    const Scalar wo = Scalar(1) / on_.offset_walk_mps2;
    Mat jp = Mat::Zero();
    jp(0, 0) = -wb * tr.f(0, 0);
    jp(0, 1) = -wb * tr.f(0, 1);
    jp(1, 0) = -wr * tr.f(1, 0);
    jp(1, 1) = -wr * tr.f(1, 1);
    jp(2, 2) = -wo;
    Mat jn = Mat::Zero();
    jn(0, 0) = wb;
    jn(1, 1) = wr;
    jn(2, 2) = wo;
    Vec e0;
    e0(0) = -wb * tr.g(0) * s.steering_angle_rad;
    e0(1) = -wr * tr.g(1) * s.steering_angle_rad;
    e0(2) = Scalar(0);
    t.dyn_info_prev.noalias() = jp.transpose() * jp;
    t.dyn_cross.noalias() = jn.transpose() * jp;
    t.dyn_rhs_prev.noalias() = -(jp.transpose() * e0);
    t.dyn_rhs_next.noalias() = -(jn.transpose() * e0);
    return t;
  }

  void restart_window() {
    count_ = 0;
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

  // Marginalise the oldest state (Schur complement) into the prior on the next.
  void slide() {
    const Terms& t0 = terms_[index(0)];
    Mat a00 = prior_info_ + t0.meas_info + t0.dyn_info_prev;
    const Vec g0 = prior_rhs_ + t0.meas_rhs + t0.dyn_rhs_prev;
    const Eigen::LLT<Mat> llt(a00);
    if (llt.info() == Eigen::Success) {
      const Mat ainv_st = llt.solve(t0.dyn_cross.transpose());  // A00^{-1} S^T
      prior_info_ = dyn_info_next_ - t0.dyn_cross * ainv_st;
      prior_info_ = Scalar(0.5) * (prior_info_ + prior_info_.transpose());
      prior_rhs_ = t0.dyn_rhs_next - ainv_st.transpose() * g0;
    } else {
      restart_window();
      return;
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
    if (!chain_.solve(d, s, g, n, x, cov)) return false;
    for (std::size_t b = 0; b < n; ++b) {
      if (!x[b].allFinite() || !(cov[b](0, 0) >= Scalar(0))) return false;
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
  BlockChain<Scalar, 3, kBlocks> chain_{};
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
