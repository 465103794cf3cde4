// The baseline a user would write first for the fixed-lag window: stack every
// whitened factor row (from the factor functions of bicycle_model.hpp) into a
// dense A and b, form the 12x12 normal equations A^T A x = A^T b and solve them
// with Eigen's dense LLT; sigma of beta from the diagonal of (A^T A)^{-1}
// (LLT solve of the identity). Same window and priors as FixedLagSmoother in
// `paper` mode (the authors' program), so the two can be checked against each
// other. Fixed-size Eigen types (no heap) or dynamic ones (MatrixXd, heap per
// step), chosen by the template argument.
#pragma once

#include <cmath>
#include <cstddef>
#include <type_traits>

#include <Eigen/Dense>

#include "sideslip/core/sideslip.hpp"

namespace sideslip::bench {

template <typename Scalar>
struct DenseOutput {
  core::Estimate<Scalar> newest{};
  core::Estimate<Scalar> window_start{};
  bool solved{false};
};

template <typename Scalar, std::size_t M, bool kDynamic>
class DenseWindowSolver {
  static constexpr int kRows = 2 + 4 * static_cast<int>(M);  // prior + 4 rows per sample
  static constexpr int kCols = 2 * (static_cast<int>(M) + 1);
  using MatA = std::conditional_t<kDynamic, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>,
                                  Eigen::Matrix<Scalar, kRows, kCols>>;
  using VecB = std::conditional_t<kDynamic, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>,
                                  Eigen::Matrix<Scalar, kRows, 1>>;
  using MatH = std::conditional_t<kDynamic, Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>,
                                  Eigen::Matrix<Scalar, kCols, kCols>>;
  using VecX = std::conditional_t<kDynamic, Eigen::Matrix<Scalar, Eigen::Dynamic, 1>,
                                  Eigen::Matrix<Scalar, kCols, 1>>;

 public:
  void configure(const core::EstimatorConfig<Scalar>& cfg) {
    cfg_ = cfg;
    model_ = core::ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    a_.resize(kRows, kCols);
    b_.resize(kRows);
    x_.resize(kCols);
    restart();
  }

  DenseOutput<Scalar> step(const core::Sample<Scalar>& in, bool want_sigma) {
    DenseOutput<Scalar> out;
    const core::GatedSample<Scalar> gs = gate_.gate(cfg_.limits, in);
    if (!gs.fuse) {
      restart();
      return out;
    }
    if (count_ == M) {
      // Slide: the window prior (sigma_window) centred on the previous block 1.
      prior_mean_ = next_prior_mean_;
      prior_sigma_ = cfg_.noise.window_prior;
      head_ = (head_ + 1) % M;
      --count_;
    }
    window_[(head_ + count_) % M] = gs;
    ++count_;
    // Warm-up windows (fewer than M samples) are not solved by this baseline;
    // the Stanford lap never drops below min speed, so timed steps are full.
    if (count_ < M) return out;
    solve(want_sigma, &out);
    return out;
  }

 private:
  void restart() {
    gate_.reset();
    count_ = 0;
    head_ = 0;
    // The authors' first window: sigma = 100 and sigma_window priors, both on
    // zero, are one prior with the summed information.
    const Scalar w = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior) +
                     Scalar(1) / (cfg_.noise.window_prior * cfg_.noise.window_prior);
    prior_sigma_ = Scalar(1) / std::sqrt(w);
    prior_mean_ = core::zero_vec2<Scalar>();
    next_prior_mean_ = prior_mean_;
  }

  void solve(bool want_sigma, DenseOutput<Scalar>* out) {
    const core::FactorNoise<Scalar>& n = cfg_.noise;
    const core::Vec2<Scalar> z = core::zero_vec2<Scalar>();
    a_.setZero();
    b_.setZero();
    core::Vec2<Scalar> e2;
    core::Mat2<Scalar> j2;
    core::prior_factor(z, prior_mean_, prior_sigma_, prior_sigma_, &e2, &j2);
    a_.template block<2, 2>(0, 0) = j2;
    b_.template segment<2>(0) = -e2;
    int row = 2;
    for (std::size_t k = 0; k < M; ++k) {
      const core::GatedSample<Scalar>& gs = window_[(head_ + k) % M];
      const core::Sample<Scalar>& s = gs.sample;
      const int col = 2 * static_cast<int>(k);
      Scalar e0 = 0;
      core::RowVec2<Scalar> jr;
      if (gs.use_yaw_rate) {
        core::yaw_rate_factor(z, s.yaw_rate_radps, n.yaw_rate_meas_radps, &e0, &jr);
        a_.template block<1, 2>(row, col) = jr;
        b_(row) = -e0;
      }
      if (gs.use_lateral_accel) {
        core::lateral_accel_factor(model_, z, s.lateral_accel_mps2, s.speed_mps,
                                   s.steering_angle_rad, n.lateral_accel_mps2, &e0, &jr);
        a_.template block<1, 2>(row + 1, col) = jr;
        b_(row + 1) = -e0;
      }
      core::Mat2<Scalar> jn;
      core::dynamics_factor(model_, z, z, s.speed_mps, s.steering_angle_rad, n.beta_dynamics_rad,
                            n.yaw_rate_dynamics_radps, &e2, &j2, &jn);
      a_.template block<2, 2>(row + 2, col) = j2;
      a_.template block<2, 2>(row + 2, col + 2) = jn;
      b_.template segment<2>(row + 2) = -e2;
      row += 4;
    }
    const MatH h = a_.transpose() * a_;
    const VecX g = a_.transpose() * b_;
    const Eigen::LLT<MatH> llt(h);
    if (llt.info() != Eigen::Success) {
      restart();
      return;
    }
    x_ = llt.solve(g);
    const int newest = 2 * (static_cast<int>(M) - 1);
    out->newest.state.beta_rad = x_(newest);
    out->newest.state.yaw_rate_radps = x_(newest + 1);
    out->window_start.state.beta_rad = x_(0);
    out->window_start.state.yaw_rate_radps = x_(1);
    if (want_sigma) {
      const MatH cov = llt.solve(MatH::Identity(kCols, kCols));
      out->newest.beta_sigma_rad = std::sqrt(cov(newest, newest));
      out->window_start.beta_sigma_rad = std::sqrt(cov(0, 0));
    }
    next_prior_mean_(0) = x_(2);
    next_prior_mean_(1) = x_(3);
    out->solved = true;
  }

  core::EstimatorConfig<Scalar> cfg_{};
  core::ModelConstants<Scalar> model_{};
  core::InputGate<Scalar> gate_{};
  core::GatedSample<Scalar> window_[M]{};
  MatA a_{};
  VecB b_{};
  VecX x_{};
  core::Vec2<Scalar> prior_mean_{};
  core::Vec2<Scalar> next_prior_mean_{};
  Scalar prior_sigma_{1};
  std::size_t head_{0};
  std::size_t count_{0};
};

}  // namespace sideslip::bench
