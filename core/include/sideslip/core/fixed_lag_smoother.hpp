// Fixed-lag factor-graph smoother over a sliding window of WindowLength
// samples (paper §3): states s_0 .. s_M (M = WindowLength) where s_0 .. s_{M-1}
// carry the yaw-rate and lateral-acceleration factors of the last M samples
// and s_M is the one-step prediction (the authors' window i holds states
// i .. i+M). A prior on s_0 closes the window: 6 blocks for M = 5.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/core/block_tridiagonal.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

template <typename Scalar>
struct SmootherOutput {
  Status status{kStatusNoEstimate};
  Estimate<Scalar> newest{};        // lag 0: the sample just stepped
  Estimate<Scalar> window_start{};  // lag window_samples - 1 (M - 1 once warm)
  Estimate<Scalar> predicted{};     // one-step prediction of the next sample
  std::size_t window_samples{0};    // 0 while not fusing (low speed)
};

template <typename Scalar, std::size_t WindowLength = 5>
class FixedLagSmoother {
  static_assert(WindowLength >= 1, "window holds at least one sample");
  static_assert(WindowLength <= 64, "window capacity is bounded");

 public:
  static constexpr std::size_t kWindowLength = WindowLength;
  static constexpr std::size_t kBlocks = WindowLength + 1;

  // Returns kStatusOk or kStatusInvalidConfig; check() names the bad field.
  Status configure(const EstimatorConfig<Scalar>& cfg) {
    check_ = validate(cfg);
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    model_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    dyn_info_next_ = dynamics_info_next(cfg.noise);
    reset();
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }
  const EstimatorConfig<Scalar>& config() const { return cfg_; }

  // Forget everything; the next fused sample starts from the initial prior.
  void reset() {
    gate_.reset();
    restart_window();
  }

  SmootherOutput<Scalar> step(const Sample<Scalar>& in) {
    SmootherOutput<Scalar> out;
    if (!configured_) {
      out.status = kStatusInvalidConfig | kStatusNoEstimate;
      return out;
    }
    const GatedSample<Scalar> gs = gate_.gate(cfg_.limits, in);
    out.status = gs.status;
    if (!gs.fuse) {
      restart_window();
      low_speed_output(gs, &out);
      return out;
    }
    if (count_ == WindowLength) slide();
    terms_[index(count_)] = sample_terms(model_, cfg_.noise, gs);
    ++count_;
    if (!solve()) {
      // Non-positive pivot: never emit garbage; restart from the initial prior
      // with only this sample, and report it.
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      terms_[index(0)] = sample_terms(model_, cfg_.noise, gs);
      count_ = 1;
      if (!solve()) {
        restart_window();
        out.status |= kStatusNoEstimate;
        return out;
      }
    }
    if (count_ < WindowLength) out.status |= kStatusWarmingUp;
    out.window_samples = count_;
    estimate_at_lag(0, &out.newest);
    estimate_at_lag(count_ - 1, &out.window_start);
    out.predicted = estimate_of_block(count_);
    return out;
  }

  // Estimate of the sample `lag` steps before the newest one, from the last
  // solve. Returns false if that sample is not in the window.
  bool estimate_at_lag(std::size_t lag, Estimate<Scalar>* e) const {
    if (lag >= count_) return false;
    *e = estimate_of_block(count_ - 1 - lag);
    return true;
  }

  std::size_t window_samples() const { return count_; }

 private:
  Estimate<Scalar> estimate_of_block(std::size_t b) const {
    Estimate<Scalar> e;
    e.state.beta_rad = x_[b](0);
    e.state.yaw_rate_radps = x_[b](1);
    e.beta_sigma_rad = beta_sigma_[b];
    return e;
  }

  std::size_t index(std::size_t k) const { return (head_ + k) % WindowLength; }

  void restart_window() {
    count_ = 0;
    head_ = 0;
    const Scalar w0 = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior);
    Scalar w = w0;
    if (cfg_.prior_mode == PriorMode::kPaper) {
      // The authors' first window carries both the sigma = 100 priors and the
      // window prior, both centred on the initial value (zero).
      w += Scalar(1) / (cfg_.noise.window_prior * cfg_.noise.window_prior);
    }
    prior_info_ = diag2(w, w);
    prior_rhs_ = zero_vec2<Scalar>();
    for (std::size_t b = 0; b < kBlocks; ++b) {
      x_[b] = zero_vec2<Scalar>();
      beta_sigma_[b] = Scalar(0);
    }
  }

  // Drop the oldest sample; its information moves into the prior on s_1.
  void slide() {
    const SampleTerms<Scalar>& t0 = terms_[index(0)];
    if (cfg_.prior_mode == PriorMode::kMarginal) {
      // Schur complement of s_0 over the factors that touch it: the prior, its
      // measurements and the dynamics s_0 -> s_1.
      Mat2<Scalar> a00 = prior_info_ + t0.meas_info + t0.dyn_info_prev;
      a00(0, 1) = a00(1, 0);
      const Vec2<Scalar> g0 = prior_rhs_ + t0.meas_rhs + t0.dyn_rhs_prev;
      BlockCholeskyCell<Scalar> c0;
      if (block_forward_first(a00, g0, &c0)) {
        // B = S L^{-T}; the prior on s_1 is (W - B B^T, g_1 - B y_0).
        const Mat2<Scalar> b = right_solve_lower_transpose(t0.dyn_cross, c0.diag);
        const Mat2<Scalar> bbt = mul_a_at(b);
        const Vec2<Scalar> by = mul(b, c0.y);
        prior_info_(0, 0) = dyn_info_next_(0, 0) - bbt(0, 0);
        prior_info_(1, 0) = dyn_info_next_(1, 0) - bbt(1, 0);
        prior_info_(0, 1) = prior_info_(1, 0);
        prior_info_(1, 1) = dyn_info_next_(1, 1) - bbt(1, 1);
        prior_rhs_(0) = t0.dyn_rhs_next(0) - by(0);
        prior_rhs_(1) = t0.dyn_rhs_next(1) - by(1);
      } else {
        // Cannot happen for a window that solved; fall back to the initial prior.
        restart_prior_only();
      }
    } else {
      const Scalar w = Scalar(1) / (cfg_.noise.window_prior * cfg_.noise.window_prior);
      prior_info_ = diag2(w, w);
      prior_rhs_(0) = w * x_[1](0);
      prior_rhs_(1) = w * x_[1](1);
    }
    head_ = (head_ + 1) % WindowLength;
    --count_;
  }

  void restart_prior_only() {
    const Scalar w = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior);
    prior_info_ = diag2(w, w);
    prior_rhs_ = zero_vec2<Scalar>();
  }

  // Assemble and solve blocks 0 .. count_ (count_ >= 1).
  bool solve() {
    const std::size_t n = count_ + 1;
    for (std::size_t b = 0; b < n; ++b) {
      Mat2<Scalar> d = zero2<Scalar>();
      Vec2<Scalar> g = zero_vec2<Scalar>();
      if (b == 0) {
        d = prior_info_;
        g = prior_rhs_;
      } else {
        const SampleTerms<Scalar>& tp = terms_[index(b - 1)];
        d = d + dyn_info_next_;
        g = g + tp.dyn_rhs_next;
      }
      if (b < count_) {
        const SampleTerms<Scalar>& t = terms_[index(b)];
        d = d + t.meas_info + t.dyn_info_prev;
        g = g + t.meas_rhs + t.dyn_rhs_prev;
      }
      d(0, 1) = d(1, 0);
      bool ok = false;
      if (b == 0) {
        ok = block_forward_first(d, g, &cells_[0]);
      } else {
        ok = block_forward_next(&cells_[b - 1], d, terms_[index(b - 1)].dyn_cross, g, &cells_[b]);
      }
      if (!ok) return false;
    }
    block_back_substitute(cells_, n);
    Mat2<Scalar> cov[kBlocks];
    block_marginal_covariances(cells_, n, 0, cov);
    for (std::size_t b = 0; b < n; ++b) {
      if (!all_finite(cells_[b].y) || !(cov[b](0, 0) >= Scalar(0))) return false;
      x_[b] = cells_[b].y;
      beta_sigma_[b] = std::sqrt(cov[b](0, 0));
    }
    return true;
  }

  void low_speed_output(const GatedSample<Scalar>& gs, SmootherOutput<Scalar>* out) const {
    Estimate<Scalar> e;
    e.state.beta_rad = kinematic_beta(model_, gs.sample.steering_angle_rad);
    e.state.yaw_rate_radps = gs.use_yaw_rate ? gs.sample.yaw_rate_radps : Scalar(0);
    e.beta_sigma_rad = Scalar(0);  // not an estimate with a covariance
    out->newest = e;
    out->window_start = e;
    out->predicted = e;
    out->window_samples = 0;
  }

  EstimatorConfig<Scalar> cfg_{};
  ModelConstants<Scalar> model_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Mat2<Scalar> dyn_info_next_{};
  Mat2<Scalar> prior_info_{};
  Vec2<Scalar> prior_rhs_{};
  SampleTerms<Scalar> terms_[WindowLength]{};
  BlockCholeskyCell<Scalar> cells_[kBlocks]{};
  Vec2<Scalar> x_[kBlocks]{};
  Scalar beta_sigma_[kBlocks]{};
  std::size_t head_{0};
  std::size_t count_{0};
  bool configured_{false};
};

}  // namespace sideslip::core
