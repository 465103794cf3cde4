// The one fixed-lag window of the linear smoothers (paper §3): states s_0 .. s_M (M the window
// length) where s_0 .. s_{M-1} carry the measurement factors of the last M samples and s_M is
// the one-step prediction (the authors' window i holds states i .. i+M). A prior on s_0 closes
// the window: 6 blocks for M = 5. Written once here: the ring buffer of per-sample factor
// terms, the input gate, the low-speed readout and restart, the marginalisation of the oldest
// state into the prior (a Schur complement), the solve (block_ldlt.hpp, N x N blocks), and the
// lag readout with sigma_beta.
//
// What differs between estimators is a model policy (fixed_lag_smoother.hpp: [beta, r];
// offset_smoother.hpp: [beta, r, b_ay]):
//   using Scalar; static constexpr int kN;            state size
//   static constexpr bool kPaperPrior;                 honours PriorMode::kPaper
//   struct Settings; static ParamCheck validate(const Settings&);
//   void configure(const EstimatorConfig<Scalar>&, const Settings&);
//   const ModelConstants<Scalar>& constants() const;   for the low-speed (kinematic) readout
//   WindowTerms<Scalar, kN> terms(cfg, gated sample) const;  one sample's normal equations
//   BlockMat<Scalar, kN> dynamics_info_next(cfg) const;      J_next^T J_next (constant)
//   Scalar initial_information(cfg, i) const;          the initial prior's diagonal, state i
// The models are linear, so each sample's terms are built once (linearised at x = 0) and
// kept; lag 0 then equals the batch solution of every sample so far (marginal mode).
//
// Capacity is a compile-time bound (the arrays); the window length is chosen at configure()
// within it, so one instantiation serves every length (the host tools run 1..20 with one).
// Fixed capacities, no heap, no exceptions, no virtual calls.
#pragma once

#include <cmath>
#include <cstddef>

#include "sideslip/core/block_ldlt.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/input_gate.hpp"
#include "sideslip/core/status.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::core {

// What the window keeps of one sample's factors: only the sums the solve reads, as plain
// scalars (11 for N = 2: 88 bytes in double, which keeps FixedLagSmoother<double, 5> under
// 1 KiB). `own` is the measurements plus the dynamics factor k -> k+1 on x_k (lower triangle,
// LdltCell's packing), `cross` that factor's block (k+1, k), `next_rhs` its rhs on x_{k+1}.
template <typename Scalar, int N>
struct WindowTerms {
  static constexpr std::size_t kPacked = LdltCell<Scalar, N>::kPacked;
  Scalar own[kPacked];
  Scalar own_rhs[kBlockDim<N>];
  Scalar cross[kBlockDim<N>][kBlockDim<N>];
  Scalar next_rhs[kBlockDim<N>];

  BlockMat<Scalar, N> cross_block() const {
    BlockMat<Scalar, N> m;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) m(i, j) = cross[i][j];
    }
    return m;
  }
};

template <typename Scalar>
struct SmootherOutput {
  Status status{kStatusNoEstimate};
  Estimate<Scalar> newest{};        // lag 0: the sample just stepped
  Estimate<Scalar> window_start{};  // lag window_samples - 1 (M - 1 once warm)
  Estimate<Scalar> predicted{};     // one-step prediction of the next sample
  std::size_t window_samples{0};    // 0 while not fusing (low speed)
};

template <typename Model, std::size_t Capacity>
class FixedLagWindow {
  static_assert(Capacity >= 1, "window holds at least one sample");
  static_assert(Capacity <= 64, "window capacity is bounded");

 public:
  using Scalar = typename Model::Scalar;
  using Settings = typename Model::Settings;
  static constexpr int kN = Model::kN;
  static constexpr std::size_t kCapacity = Capacity;
  static constexpr std::size_t kBlocks = Capacity + 1;
  using State = BlockVec<Scalar, kN>;

  // Returns kStatusOk or kStatusInvalidConfig; check() names the bad field. window_length is
  // M, 1 .. Capacity.
  Status configure(const EstimatorConfig<Scalar>& cfg, const Settings& settings = Settings{},
                   std::size_t window_length = Capacity) {
    check_ = validate(cfg);
    if (check_.ok()) check_ = Model::validate(settings);
    if (check_.ok() && (window_length < 1 || window_length > Capacity)) {
      check_ = {"window_length", "must be 1 .. the window's capacity"};
    }
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    length_ = window_length;
    model_.configure(cfg, settings);
    dyn_info_next_ = model_.dynamics_info_next(cfg);
    reset();
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }
  const EstimatorConfig<Scalar>& config() const { return cfg_; }
  const Model& model() const { return model_; }
  std::size_t window_length() const { return length_; }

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
    if (count_ == length_) slide();
    terms_[index(count_)] = model_.terms(cfg_, gs);
    ++count_;
    if (!solve()) {
      // Non-positive pivot: never emit garbage; restart from the initial prior
      // with only this sample, and report it.
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      terms_[index(0)] = model_.terms(cfg_, gs);
      count_ = 1;
      if (!solve()) {
        restart_window();
        out.status |= kStatusNoEstimate;
        return out;
      }
    }
    if (count_ < length_) out.status |= kStatusWarmingUp;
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

  // The whole state `lag` samples back (a model's states beyond [beta, r], e.g. the a_y
  // offset); as estimate_at_lag, with the window empty lag 0 is the low-speed [beta, r] and
  // zeros beyond.
  bool state_at_lag(std::size_t lag, State* x) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      x->setZero();
      (*x)(0) = low_speed_.state.beta_rad;
      (*x)(1) = low_speed_.state.yaw_rate_radps;
      return true;
    }
    if (lag >= count_) return false;
    *x = x_[count_ - 1 - lag];
    return true;
  }

  std::size_t window_samples() const { return count_; }

 private:
  using Mat = BlockMat<Scalar, kN>;
  using Cell = LdltCell<Scalar, kN>;

  Estimate<Scalar> estimate_of_block(std::size_t b) const {
    Estimate<Scalar> e;
    e.state.beta_rad = x_[b](0);
    e.state.yaw_rate_radps = x_[b](1);
    e.beta_sigma_rad = beta_sigma_[b];
    return e;
  }

  std::size_t index(std::size_t k) const { return (head_ + k) % length_; }

  bool paper_prior() const { return Model::kPaperPrior && cfg_.prior_mode == PriorMode::kPaper; }

  void restart_window() {
    count_ = 0;
    head_ = 0;
    low_speed_ = Estimate<Scalar>{};
    prior_info_.setZero();
    for (int i = 0; i < kN; ++i) {
      Scalar w = model_.initial_information(cfg_, i);
      if (paper_prior()) {
        // The authors' first window carries both the sigma = 100 priors and the
        // window prior, both centred on the initial value (zero).
        w += Scalar(1) / (cfg_.noise.window_prior * cfg_.noise.window_prior);
      }
      prior_info_(i, i) = w;
    }
    prior_rhs_.setZero();
    for (std::size_t b = 0; b < kBlocks; ++b) {
      x_[b].setZero();
      beta_sigma_[b] = Scalar(0);
    }
  }

  // Drop the oldest sample; its information moves into the prior on s_1.
  void slide() {
    const WindowTerms<Scalar, kN>& t0 = terms_[index(0)];
    if (!paper_prior()) {
      // Schur complement of s_0 over the factors that touch it: the prior, its
      // measurements and the dynamics s_0 -> s_1.
      Mat a00;
      BlockVec<Scalar, kN> g0;
      for (int i = 0; i < kN; ++i) {
        for (int j = 0; j <= i; ++j) {
          a00(i, j) = prior_info_(i, j) + t0.own[Cell::at(i, j)];
          a00(j, i) = a00(i, j);
        }
        g0(i) = prior_rhs_(i) + t0.own_rhs[i];
      }
      Cell c0;
      if (ldlt_forward_first(a00, g0, &c0)) {
        // Eliminating s_0 leaves on s_1 the prior (W - K S^T, g_1 - K g_0): the Schur step
        // of the next block of the forward elimination with D = W.
        BlockVec<Scalar, kN> g1;
        for (int i = 0; i < kN; ++i) g1(i) = t0.next_rhs[i];
        Scalar p[Cell::kPacked];
        Scalar y[kBlockDim<kN>];
        ldlt_schur(&c0, dyn_info_next_, t0.cross_block(), g1, p, y);
        for (int i = 0; i < kN; ++i) {
          for (int j = 0; j < kN; ++j) prior_info_(i, j) = p[Cell::at(i, j)];
          prior_rhs_(i) = y[i];
        }
      } else {
        // Cannot happen: a00 is the pivot the last solve inverted. Fall back to the
        // initial prior.
        restart_prior_only();
      }
    } else {
      const Scalar w = Scalar(1) / (cfg_.noise.window_prior * cfg_.noise.window_prior);
      prior_info_.setZero();
      for (int i = 0; i < kN; ++i) {
        prior_info_(i, i) = w;
        prior_rhs_(i) = w * x_[1](i);
      }
    }
    head_ = (head_ + 1) % length_;
    --count_;
  }

  void restart_prior_only() {
    prior_info_.setZero();
    for (int i = 0; i < kN; ++i) prior_info_(i, i) = model_.initial_information(cfg_, i);
    prior_rhs_.setZero();
  }

  // Assemble and solve blocks 0 .. count_ (count_ >= 1). The elimination
  // cells are scratch of this call only, so they live on the stack, not in
  // the object.
  bool solve() {
    const std::size_t n = count_ + 1;
    Cell cells[kBlocks];
    for (std::size_t b = 0; b < n; ++b) {
      Mat d;
      BlockVec<Scalar, kN> g;
      if (b == 0) {
        d = prior_info_;
        g = prior_rhs_;
      } else {
        const WindowTerms<Scalar, kN>& tp = terms_[index(b - 1)];
        d = dyn_info_next_;
        for (int i = 0; i < kN; ++i) g(i) = tp.next_rhs[i];
      }
      if (b < count_) {
        // Only the lower triangle is read by the elimination.
        const WindowTerms<Scalar, kN>& t = terms_[index(b)];
        for (int i = 0; i < kN; ++i) {
          for (int j = 0; j <= i; ++j) d(i, j) += t.own[Cell::at(i, j)];
          g(i) += t.own_rhs[i];
        }
      }
      bool ok = false;
      if (b == 0) {
        ok = ldlt_forward_first(d, g, &cells[0]);
      } else {
        ok = ldlt_forward_next(&cells[b - 1], d, terms_[index(b - 1)].cross_block(), g, &cells[b]);
      }
      if (!ok) return false;
    }
    ldlt_back_substitute(cells, n);
    Mat sigma = ldlt_last_covariance(cells[n - 1]);
    for (std::size_t b = n; b-- > 0;) {
      if (b + 1 < n) sigma = ldlt_covariance_step(cells[b], sigma);
      for (int i = 0; i < kN; ++i) {
        if (!std::isfinite(cells[b].y[i])) return false;
      }
      if (!(sigma(0, 0) >= Scalar(0))) return false;
      for (int i = 0; i < kN; ++i) x_[b](i) = cells[b].y[i];
      beta_sigma_[b] = std::sqrt(sigma(0, 0));
    }
    return true;
  }

  void low_speed_output(const GatedSample<Scalar>& gs, SmootherOutput<Scalar>* out) {
    const Estimate<Scalar> e = low_speed_estimate(model_.constants(), gs);
    low_speed_ = e;
    out->newest = e;
    out->window_start = e;
    out->predicted = e;
    out->window_samples = 0;
  }

  EstimatorConfig<Scalar> cfg_{};
  Model model_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Mat dyn_info_next_{};
  Mat prior_info_{};
  BlockVec<Scalar, kN> prior_rhs_{};
  WindowTerms<Scalar, kN> terms_[Capacity]{};
  State x_[kBlocks]{};
  Scalar beta_sigma_[kBlocks]{};
  Estimate<Scalar> low_speed_{};  // the readout while the window is empty
  std::size_t head_{0};
  std::size_t count_{0};
  std::size_t length_{Capacity};
  bool configured_{false};
};

}  // namespace sideslip::core
