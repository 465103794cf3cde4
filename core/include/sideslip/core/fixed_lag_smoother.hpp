// Fixed-lag factor-graph smoother over a sliding window of WindowLength
// samples (paper §3): states s_0 .. s_M (M = WindowLength) where s_0 .. s_{M-1}
// carry the yaw-rate and lateral-acceleration factors of the last M samples
// and s_M is the one-step prediction (the authors' window i holds states
// i .. i+M). A prior on s_0 closes the window: 6 blocks for M = 5.
#pragma once

#include <cstddef>
#include <cstdint>

#include "sideslip/core/block_ldlt.hpp"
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
    terms_[index(count_)] = WindowTerms::from(sample_terms(model_, cfg_.noise, gs));
    ++count_;
    if (!solve()) {
      // Non-positive pivot: never emit garbage; restart from the initial prior
      // with only this sample, and report it.
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      terms_[index(0)] = WindowTerms::from(sample_terms(model_, cfg_.noise, gs));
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
  // solve. Returns false if that sample is not in the window. The readout
  // convention of every fixed-lag smoother: with nothing fused (window empty),
  // lag 0 is the last step's low-speed (kinematic) estimate, or zeros after a
  // failed step; the step's status says which (kStatusLowSpeed / kStatusNoEstimate).
  bool estimate_at_lag(std::size_t lag, Estimate<Scalar>* e) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      *e = low_speed_;
      return true;
    }
    if (lag >= count_) return false;
    *e = estimate_of_block(count_ - 1 - lag);
    return true;
  }

  std::size_t window_samples() const { return count_; }

 private:
  // What the window keeps of one sample's factor terms: only the sums the
  // solve reads (measurements + dynamics on x_k), as plain scalars. Why: the
  // full SampleTerms with Eigen's aligned blocks is 144 bytes in double; this
  // is 88, which keeps FixedLagSmoother<double, 5> under 1 KiB.
  struct WindowTerms {
    Scalar own00, own10, own11;                 // meas_info + dyn_info_prev (lower triangle)
    Scalar own_rhs0, own_rhs1;                  // meas_rhs + dyn_rhs_prev
    Scalar cross00, cross01, cross10, cross11;  // dyn_cross, block (k+1, k)
    Scalar next_rhs0, next_rhs1;                // dyn_rhs_next
    static WindowTerms from(const SampleTerms<Scalar>& t) {
      WindowTerms w;
      w.own00 = t.meas_info(0, 0) + t.dyn_info_prev(0, 0);
      w.own10 = t.meas_info(1, 0) + t.dyn_info_prev(1, 0);
      w.own11 = t.meas_info(1, 1) + t.dyn_info_prev(1, 1);
      w.own_rhs0 = t.meas_rhs(0) + t.dyn_rhs_prev(0);
      w.own_rhs1 = t.meas_rhs(1) + t.dyn_rhs_prev(1);
      w.cross00 = t.dyn_cross(0, 0);
      w.cross01 = t.dyn_cross(0, 1);
      w.cross10 = t.dyn_cross(1, 0);
      w.cross11 = t.dyn_cross(1, 1);
      w.next_rhs0 = t.dyn_rhs_next(0);
      w.next_rhs1 = t.dyn_rhs_next(1);
      return w;
    }
    Mat2<Scalar> cross() const {
      Mat2<Scalar> m;
      m(0, 0) = cross00;
      m(0, 1) = cross01;
      m(1, 0) = cross10;
      m(1, 1) = cross11;
      return m;
    }
  };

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
    low_speed_ = Estimate<Scalar>{};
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
    const WindowTerms& t0 = terms_[index(0)];
    if (cfg_.prior_mode == PriorMode::kMarginal) {
      // Schur complement of s_0 over the factors that touch it: the prior, its
      // measurements and the dynamics s_0 -> s_1.
      Mat2<Scalar> a00;
      a00(0, 0) = prior_info_(0, 0) + t0.own00;
      a00(1, 0) = prior_info_(1, 0) + t0.own10;
      a00(0, 1) = a00(1, 0);
      a00(1, 1) = prior_info_(1, 1) + t0.own11;
      Vec2<Scalar> g0;
      g0(0) = prior_rhs_(0) + t0.own_rhs0;
      g0(1) = prior_rhs_(1) + t0.own_rhs1;
      LdltCell<Scalar, 2> c0;
      if (ldlt_forward_first(a00, g0, &c0)) {
        // Eliminating s_0 leaves on s_1 the prior (W - K S^T, g_1 - K g_0): the Schur step
        // of the next block of the forward elimination with D = W.
        Vec2<Scalar> g1;
        g1(0) = t0.next_rhs0;
        g1(1) = t0.next_rhs1;
        Scalar p[3];
        Scalar y[2];
        ldlt_schur(&c0, dyn_info_next_, t0.cross(), g1, p, y);
        prior_info_(0, 0) = p[0];
        prior_info_(1, 0) = p[1];
        prior_info_(0, 1) = p[1];
        prior_info_(1, 1) = p[2];
        prior_rhs_(0) = y[0];
        prior_rhs_(1) = y[1];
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

  // Assemble and solve blocks 0 .. count_ (count_ >= 1). The elimination
  // cells are scratch of this call only, so they live on the stack, not in
  // the object.
  bool solve() {
    const std::size_t n = count_ + 1;
    LdltCell<Scalar, 2> cells[kBlocks];
    for (std::size_t b = 0; b < n; ++b) {
      Mat2<Scalar> d;
      Vec2<Scalar> g;
      if (b == 0) {
        d = prior_info_;
        g = prior_rhs_;
      } else {
        const WindowTerms& tp = terms_[index(b - 1)];
        d = dyn_info_next_;
        g(0) = tp.next_rhs0;
        g(1) = tp.next_rhs1;
      }
      if (b < count_) {
        const WindowTerms& t = terms_[index(b)];
        d(0, 0) += t.own00;
        d(1, 0) += t.own10;
        d(1, 1) += t.own11;
        g(0) += t.own_rhs0;
        g(1) += t.own_rhs1;
      }
      bool ok = false;
      if (b == 0) {
        ok = ldlt_forward_first(d, g, &cells[0]);
      } else {
        ok = ldlt_forward_next(&cells[b - 1], d, terms_[index(b - 1)].cross(), g, &cells[b]);
      }
      if (!ok) return false;
    }
    ldlt_back_substitute(cells, n);
    Mat2<Scalar> sigma = ldlt_last_covariance(cells[n - 1]);
    for (std::size_t b = n; b-- > 0;) {
      if (b + 1 < n) sigma = ldlt_covariance_step(cells[b], sigma);
      if (!std::isfinite(cells[b].y[0]) || !std::isfinite(cells[b].y[1]) ||
          !(sigma(0, 0) >= Scalar(0))) {
        return false;
      }
      x_[b](0) = cells[b].y[0];
      x_[b](1) = cells[b].y[1];
      beta_sigma_[b] = std::sqrt(sigma(0, 0));
    }
    return true;
  }

  void low_speed_output(const GatedSample<Scalar>& gs, SmootherOutput<Scalar>* out) {
    const Estimate<Scalar> e = low_speed_estimate(model_, gs);
    low_speed_ = e;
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
  WindowTerms terms_[WindowLength]{};
  Vec2<Scalar> x_[kBlocks]{};
  Scalar beta_sigma_[kBlocks]{};
  Estimate<Scalar> low_speed_{};  // the readout while the window is empty
  std::size_t head_{0};
  std::size_t count_{0};
  bool configured_{false};
};

}  // namespace sideslip::core
