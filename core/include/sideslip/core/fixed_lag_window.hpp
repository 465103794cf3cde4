// The one fixed-lag window of every fixed-lag smoother (paper §3): states s_0 .. s_M (M the
// window length) where s_0 .. s_{M-1} carry the measurement factors of the last M samples and
// s_M is the one-step prediction (the authors' window i holds states i .. i+M). A prior on s_0
// closes the window: 6 blocks for M = 5. Written once here: the ring buffer of the window's
// samples, the input gate, the low-speed readout and restart, the marginalisation of the oldest
// state into the prior (a Schur complement), the solve (block_ldlt.hpp, N x N blocks), the
// restart on a failed solve, and the lag readout with sigma_beta.
//
// What differs between estimators is a model policy (fixed_lag_smoother.hpp: [beta, r];
// offset_smoother.hpp: [beta, r, b_ay]; nonlinear_smoother.hpp: the saturating tyres):
//   using Scalar; static constexpr int kN;            state size
//   static constexpr bool kPaperPrior;                 honours PriorMode::kPaper
//   static constexpr bool kRelinearise;                linear (false) or Gauss-Newton (true)
//   static constexpr bool kLinearMonitorHooks;         linear: has the monitor hooks below
//   struct Settings; static ParamCheck validate(const Settings&);
//   using Kept; using Output;                          per-sample ring entry; step()'s result
//   void configure(const EstimatorConfig<Scalar>&, const Settings&);
//   const ModelConstants<Scalar>& constants() const;   for the low-speed (kinematic) readout
//   Scalar initial_information(cfg, i) const;          the initial prior's diagonal, state i
// Linear models (kRelinearise false; Kept = WindowTerms, Output = SmootherOutput):
//   WindowTerms<Scalar, kN> terms(cfg, gated sample) const;  one sample's normal equations
//   BlockMat<Scalar, kN> dynamics_info_next(cfg) const;      J_next^T J_next (constant)
// Each sample's terms are built once (linearised at x = 0) and kept; lag 0 then equals the
// batch solution of every sample so far (marginal mode). A monitored linear model also gives
//   void reset_monitor();  void begin_step();
//   Scalar innovation_nis(cfg, gated sample, predicted x, its covariance, int* dof) const;
//   void monitor(gated sample, nis, dof, x_newest, Output*);  Scalar readout_sigma(sigma) const;
// (the consistency monitor: the newest sample's innovation against the previous solve's
// prediction, which the window keeps with its full covariance).
// Relinearising models (kRelinearise true; Output derives from GaussNewtonOutput) keep the raw
// sample and give, at a linearisation point, the factors' normal-equation pieces and cost:
//   static constexpr int kMaxIterations;  State initial_point() const;
//   Kept keep(gated sample) const;  State predict(x, kept) const;
//   Linearised linearise(kept, x_b, x_b+1, const PointCache* or nullptr: compute) const;
//   Scalar sample_cost(kept, x_b, x_b+1, PointCache*) const;  (PointCache: what a cost
//   evaluation at x_b leaves for a linearisation at the same x_b, e.g. the tyre forces)
//   bool diverged(x) const;  and the monitor hooks named in step() (reset_state, begin_step,
//   on_low_speed, before_append, enter_fallback, innovation_nis, monitor, readout_sigma).
// Every step then runs the model's Gauss-Newton iterations over the whole window with a
// backtracking line search (each accepted step lowers the window cost), and the oldest state
// is marginalised at its current estimate into a prior stored with its linearisation point.
//
// Capacity is a compile-time bound (the arrays); the window length is chosen at configure()
// within it, so one instantiation serves every length (the host tools run 1..20 with one).
// Fixed capacities, no heap, no exceptions, no virtual calls.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>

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

// What a relinearising model's step reports besides the estimates: the Gauss-Newton run and the
// consistency monitor's verdict (consistency_monitor.hpp).
template <typename Scalar, int MaxIterations>
struct GaussNewtonOutput : SmootherOutput<Scalar> {
  int iterations{0};    // Gauss-Newton iterations run this step
  Scalar last_step{0};  // max |dx| of the last accepted step (convergence check)
  // Window cost (half the sum of squared whitened residuals plus the prior's) before the
  // first iteration, cost[0], and after each accepted one, cost[1..accepted_steps].
  Scalar cost[static_cast<std::size_t>(MaxIterations) + 1U]{};
  int accepted_steps{0};
  int halvings{0};            // line-search halvings this step (all iterations)
  bool step_rejected{false};  // an iteration found no lower cost along its step
  // Consistency monitor at this step.
  Scalar nis_window{0};       // NIS summed over the monitor window
  Scalar nis_dof{0};          // its degrees of freedom
  Scalar nis_bound{0};        // chi-square bound at those degrees of freedom
  Scalar sigma_inflation{1};  // factor on sigma_beta (>= 1)
  Scalar sigma_floor_rad{0};  // added in quadrature to sigma_beta (gate violation size)
  Scalar model_sigma_rad{0};  // the model band, added in quadrature on every monitored step
};

namespace detail {
// Per-block results of the last solve. Linear models: sigma_beta, and the constant
// J_next^T J_next. Relinearising models: the block covariances and the prior's
// linearisation point.
template <typename Scalar, int N, std::size_t Blocks, bool Relinearise>
struct WindowSolution {
  BlockMat<Scalar, N> dyn_info_next{};
  Scalar beta_sigma[Blocks]{};
};
template <typename Scalar, int N, std::size_t Blocks>
struct WindowSolution<Scalar, N, Blocks, true> {
  BlockVec<Scalar, N> prior_point{};
  BlockMat<Scalar, N> cov[Blocks]{};
};
// The prediction block's covariance from the last solve, kept for a monitored linear model (a
// base of the window, so that it takes no byte where it is not kept).
template <typename Scalar, int N, bool Keep>
struct PredictionCovariance {
  BlockMat<Scalar, N> predicted_cov{};
};
template <typename Scalar, int N>
struct PredictionCovariance<Scalar, N, false> {};
// The Gauss-Newton iteration's scratch of a relinearising model (normal-equation blocks, step,
// trial point, the cost evaluations' caches): in the object, not on the stack, so that the
// cycle's worst-case stack stays within an ECU's budget (~720 bytes in float at window 5;
// scripts/firmware-budget --image blend). Every field is written before it is read in each
// step. A base of the window, so that a linear model's takes no byte.
template <typename Model, std::size_t Blocks, bool Relinearise = Model::kRelinearise>
struct GaussNewtonScratch {};
template <typename Model, std::size_t Blocks>
struct GaussNewtonScratch<Model, Blocks, true> {
  using Mat = BlockMat<typename Model::Scalar, Model::kN>;
  using State = BlockVec<typename Model::Scalar, Model::kN>;
  Mat gn_d[Blocks]{};
  Mat gn_s[Blocks]{};
  State gn_g[Blocks]{};
  State gn_dx[Blocks]{};
  Mat gn_cov[Blocks]{};
  State gn_trial[Blocks]{};
  typename Model::PointCache gn_caches[2][Blocks]{};
};
}  // namespace detail

template <typename Model, std::size_t Capacity>
class FixedLagWindow
    : private detail::PredictionCovariance<typename Model::Scalar, Model::kN,
                                           !Model::kRelinearise && Model::kLinearMonitorHooks>,
      private detail::GaussNewtonScratch<Model, Capacity + 1> {
  static_assert(Capacity >= 1, "window holds at least one sample");
  static_assert(Capacity <= 64, "window capacity is bounded");

 public:
  using Scalar = typename Model::Scalar;
  using Settings = typename Model::Settings;
  using Output = typename Model::Output;
  static constexpr int kN = Model::kN;
  static constexpr bool kRelinearise = Model::kRelinearise;
  static constexpr bool kLinearMonitor = !Model::kRelinearise && Model::kLinearMonitorHooks;
  static constexpr std::size_t kCapacity = Capacity;
  static constexpr std::size_t kBlocks = Capacity + 1;
  // Gauss-Newton: a step that does not lower the window cost is halved up to this many times.
  static constexpr int kLineSearchHalvings = 6;
  using State = BlockVec<Scalar, kN>;
  using Mat = BlockMat<Scalar, kN>;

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
    if constexpr (!kRelinearise) sol_.dyn_info_next = model_.dynamics_info_next(cfg);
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
    if constexpr (kRelinearise) model_.reset_state();
    if constexpr (kLinearMonitor) model_.reset_monitor();
  }

  Output step(const Sample<Scalar>& in) {
    Output out;
    const GatedSample<Scalar> gs = gate_.open_step(configured_, cfg_.limits, in);
    out.status = gs.status;
    if (!configured_) return out;
    if constexpr (kRelinearise || kLinearMonitor) model_.begin_step();
    if (!gs.fuse) {
      restart_window();
      if constexpr (kRelinearise) model_.on_low_speed();
      if constexpr (kLinearMonitor) model_.reset_monitor();
      low_speed_output(gs, &out);
      return out;
    }
    Scalar nis_sample = Scalar(0);
    int nis_dof = 0;
    if constexpr (kLinearMonitor) {
      // The previous solve's prediction of this sample is block count_ (before the slide).
      if (count_ >= 1) {
        nis_sample = model_.innovation_nis(cfg_, gs, x_[count_], this->predicted_cov, &nis_dof);
      }
    }
    if constexpr (kRelinearise) model_.before_append();
    if (count_ == length_) slide();
    append(gs);
    // Relinearising models: the newest sample's innovation against the previous solve's
    // prediction, warm-started into block count_ - 1 by append() (before this step's solve moves
    // it). Their window of one keeps no prediction across the slide.
    if constexpr (kRelinearise) {
      if (Capacity >= 2 && count_ >= 2) {
        const std::size_t b = count_ - 1;
        nis_sample = model_.innovation_nis(kept_[index(b)], x_[b], sol_.cov[b], &nis_dof);
      }
    }
    Solve r = solve_window(&out);
    if (r == Solve::kDiverged) {
      // Restart on the model's fallback (the linear tyres cannot run off along a flat tanh).
      out.status |= kStatusDiverged | kStatusRestarted;
      if constexpr (kRelinearise) model_.enter_fallback();
      restart_window();
      append(gs);
      r = solve_window(&out);
    }
    if (r == Solve::kNotPositiveDefinite) {
      // Non-positive pivot or a non-finite solution: never emit garbage; restart from the
      // initial prior with only this sample, and report it.
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      append(gs);
      r = solve_window(&out);
    }
    if (r != Solve::kOk) {
      restart_window();
      out.status |= kStatusNoEstimate;
      if (r == Solve::kDiverged) out.status |= kStatusDiverged;
      return out;
    }
    if (count_ < length_) out.status |= kStatusWarmingUp;
    out.window_samples = count_;
    if constexpr (kRelinearise) {
      const std::size_t b = count_ - 1;
      if (count_ >= 2) {
        model_.monitor(gs, nis_sample, nis_dof, x_[b], &kept_[index(b - 1)], &x_[b - 1], &out);
      } else {
        model_.monitor(gs, nis_sample, nis_dof, x_[b], nullptr, nullptr, &out);
      }
    }
    if constexpr (kLinearMonitor) model_.monitor(gs, nis_sample, nis_dof, x_[count_ - 1], &out);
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
  // offset or the stiffness scales); as estimate_at_lag, with the window empty lag 0 is the
  // low-speed [beta, r] and the initial prior's point beyond.
  bool state_at_lag(std::size_t lag, State* x) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      *x = initial_point();
      (*x)(0) = low_speed_.state.beta_rad;
      (*x)(1) = low_speed_.state.yaw_rate_radps;
      return true;
    }
    if (lag >= count_) return false;
    *x = x_[count_ - 1 - lag];
    return true;
  }

  std::size_t window_samples() const { return count_; }

  // Read access for independent checks of the cost (tests): window states x_0..x_count and
  // the information prior on x_0 (cost 0.5 d^T Info d - rhs^T d, d = x_0 - point; the point
  // is 0 for linear models).
  const State& window_state(std::size_t b) const { return x_[b]; }
  const Mat& prior_information() const { return prior_info_; }
  const State& prior_rhs() const { return prior_rhs_; }
  State prior_point() const {
    if constexpr (kRelinearise) {
      return sol_.prior_point;
    } else {
      return State::Zero();
    }
  }

 private:
  using Cell = LdltCell<Scalar, kN>;
  using Kept = typename Model::Kept;
  enum class Solve { kOk, kNotPositiveDefinite, kDiverged };

  State initial_point() const {
    if constexpr (kRelinearise) {
      return model_.initial_point();
    } else {
      return State::Zero();
    }
  }

  Estimate<Scalar> estimate_of_block(std::size_t b) const {
    Estimate<Scalar> e;
    e.state.beta_rad = x_[b](0);
    e.state.yaw_rate_radps = x_[b](1);
    if constexpr (kRelinearise) {
      e.beta_sigma_rad = model_.readout_sigma(sol_.cov[b](0, 0));
    } else if constexpr (kLinearMonitor) {
      e.beta_sigma_rad = model_.readout_sigma(sol_.beta_sigma[b]);
    } else {
      e.beta_sigma_rad = sol_.beta_sigma[b];
    }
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
    if constexpr (kRelinearise) {
      sol_.prior_point = model_.initial_point();
      for (std::size_t b = 0; b < kBlocks; ++b) {
        x_[b] = sol_.prior_point;
        sol_.cov[b].setZero();
      }
    } else {
      for (std::size_t b = 0; b < kBlocks; ++b) {
        x_[b].setZero();
        sol_.beta_sigma[b] = Scalar(0);
      }
    }
  }

  // The newest sample enters the ring; a relinearising model also warm-starts the new
  // prediction block from the model's prediction.
  void append(const GatedSample<Scalar>& gs) {
    if constexpr (kRelinearise) {
      kept_[index(count_)] = model_.keep(gs);
      x_[count_ + 1] = model_.predict(x_[count_], kept_[index(count_)]);
    } else {
      kept_[index(count_)] = model_.terms(cfg_, gs);
    }
    ++count_;
  }

  // Eliminating s_0 (pivot a00, rhs g0) leaves on s_1 the prior (W - K S^T, g_1 - K g_0): the
  // Schur step of the next block of the forward elimination with D = W (the dynamics factor's
  // J_next^T J_next), S its cross block and g_1 its rhs on s_1. False if a00 is not positive
  // definite.
  bool marginalise_oldest(const Mat& a00, const State& g0, const Mat& next_info, const Mat& cross,
                          const State& next_rhs) {
    Cell c0;
    if (!ldlt_forward_first(a00, g0, &c0)) return false;
    Scalar p[Cell::kPacked];
    Scalar y[kBlockDim<kN>];
    ldlt_schur(&c0, next_info, cross, next_rhs, p, y);
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) prior_info_(i, j) = p[Cell::at(i, j)];
      prior_rhs_(i) = y[i];
    }
    return true;
  }

  // Drop the oldest sample; its information moves into the prior on s_1.
  void slide() {
    if constexpr (kRelinearise) {
      // At the current estimates: the prior is stored with its linearisation point x_1.
      // No cost evaluation has left forces here: the model computes them (nullptr).
      const typename Model::Linearised l = model_.linearise(kept_[index(0)], x_[0], x_[1], nullptr);
      const Mat a00 = prior_info_ + l.own;
      const State g0 = prior_gradient(x_[0]) + l.own_g;
      if (!marginalise_oldest(a00, g0, l.next, l.cross, l.next_g)) {
        restart_window();
        return;
      }
      sol_.prior_point = x_[1];
      for (std::size_t b = 0; b < count_; ++b) {
        x_[b] = x_[b + 1];
        sol_.cov[b] = sol_.cov[b + 1];
      }
    } else if (!paper_prior()) {
      // Schur complement of s_0 over the factors that touch it: the prior, its
      // measurements and the dynamics s_0 -> s_1.
      const WindowTerms<Scalar, kN>& t0 = kept_[index(0)];
      Mat a00;
      State g0;
      State g1;
      for (int i = 0; i < kN; ++i) {
        for (int j = 0; j <= i; ++j) {
          a00(i, j) = prior_info_(i, j) + t0.own[Cell::at(i, j)];
          a00(j, i) = a00(i, j);
        }
        g0(i) = prior_rhs_(i) + t0.own_rhs[i];
        g1(i) = t0.next_rhs[i];
      }
      if (!marginalise_oldest(a00, g0, sol_.dyn_info_next, t0.cross_block(), g1)) {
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

  Solve solve_window(Output* out) {
    if constexpr (kRelinearise) {
      return gauss_newton(out);
    } else {
      (void)out;
      return solve_linear() ? Solve::kOk : Solve::kNotPositiveDefinite;
    }
  }

  // Linear models: assemble and solve blocks 0 .. count_ (count_ >= 1). The elimination
  // cells are scratch of this call only, so they live on the stack, not in the object. (A
  // member template, as the relinearising path's below: instantiated only where it is used.)
  template <int = 0>
  bool solve_linear() {
    const std::size_t n = count_ + 1;
    Cell cells[kBlocks];
    for (std::size_t b = 0; b < n; ++b) {
      Mat d;
      State g;
      if (b == 0) {
        d = prior_info_;
        g = prior_rhs_;
      } else {
        const WindowTerms<Scalar, kN>& tp = kept_[index(b - 1)];
        d = sol_.dyn_info_next;
        for (int i = 0; i < kN; ++i) g(i) = tp.next_rhs[i];
      }
      if (b < count_) {
        // Only the lower triangle is read by the elimination.
        const WindowTerms<Scalar, kN>& t = kept_[index(b)];
        for (int i = 0; i < kN; ++i) {
          for (int j = 0; j <= i; ++j) d(i, j) += t.own[Cell::at(i, j)];
          g(i) += t.own_rhs[i];
        }
      }
      bool ok = false;
      if (b == 0) {
        ok = ldlt_forward_first(d, g, &cells[0]);
      } else {
        ok = ldlt_forward_next(&cells[b - 1], d, kept_[index(b - 1)].cross_block(), g, &cells[b]);
      }
      if (!ok) return false;
    }
    ldlt_back_substitute(cells, n);
    Mat sigma = ldlt_last_covariance(cells[n - 1]);
    if constexpr (kLinearMonitor) this->predicted_cov = sigma;
    for (std::size_t b = n; b-- > 0;) {
      if (b + 1 < n) sigma = ldlt_covariance_step(cells[b], sigma);
      for (int i = 0; i < kN; ++i) {
        if (!std::isfinite(cells[b].y[i])) return false;
      }
      if (!(sigma(0, 0) >= Scalar(0))) return false;
      for (int i = 0; i < kN; ++i) x_[b](i) = cells[b].y[i];
      sol_.beta_sigma[b] = std::sqrt(sigma(0, 0));
    }
    return true;
  }

  // ---- Relinearising models only. Member templates, so that an explicit instantiation of a
  // linear window does not instantiate them.

  // Gradient side of the prior at x: rhs - Info (x - point).
  template <int = 0>
  State prior_gradient(const State& x) const {
    return prior_rhs_ - prior_info_ * (x - sol_.prior_point);
  }

  // The cost whose gradient is -g of the normal equations: prior + every factor. cache[b]:
  // what each sample's cost at x[b] leaves for a linearisation there.
  template <typename PointCache>
  Scalar window_cost(const State* x, PointCache* cache) const {
    const State d = x[0] - sol_.prior_point;
    Scalar c = Scalar(0.5) * d.dot(prior_info_ * d) - prior_rhs_.dot(d);
    for (std::size_t b = 0; b < count_; ++b)
      c += model_.sample_cost(kept_[index(b)], x[b], x[b + 1], &cache[b]);
    return c;
  }

  // Non-finite: as a failed factorisation; beyond the model's divergence bound: diverged.
  template <int = 0>
  Solve check_window(std::size_t n) const {
    for (std::size_t b = 0; b < n; ++b) {
      if (!x_[b].allFinite()) return Solve::kNotPositiveDefinite;
    }
    for (std::size_t b = 0; b < n; ++b) {
      if (model_.diverged(x_[b])) return Solve::kDiverged;
    }
    return Solve::kOk;
  }

  // The model's Gauss-Newton iterations over blocks 0 .. count_, each relinearising every
  // factor at the current solution, each step accepted only if it lowers the window cost.
  template <int = 0>
  Solve gauss_newton(Output* out) {
    const std::size_t n = count_ + 1;
    Mat* const d = this->gn_d;
    Mat* const s = this->gn_s;
    State* const g = this->gn_g;
    State* const dx = this->gn_dx;
    Mat* const cov = this->gn_cov;
    State* const trial = this->gn_trial;
    // Rounding slack of the descent test: a step that changes the cost by rounding only is
    // accepted, so an exactly linear model keeps the plain Gauss-Newton iterates.
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    // The cost evaluations' caches at x_ and at the trial point; an accepted trial becomes x_,
    // so its cache serves the next linearisation (the same bits as recomputing them).
    typename Model::PointCache* at_x = this->gn_caches[0];
    typename Model::PointCache* at_trial = this->gn_caches[1];
    Scalar cost = window_cost(x_, at_x);
    out->cost[0] = cost;
    out->accepted_steps = 0;
    out->halvings = 0;
    out->step_rejected = false;
    for (int it = 0; it < model_.iterations(); ++it) {
      for (std::size_t b = 0; b < kBlocks; ++b) {
        d[b].setZero();
        s[b].setZero();
        g[b].setZero();
        dx[b].setZero();
        cov[b].setZero();
      }
      d[0] = prior_info_;
      g[0] = prior_gradient(x_[0]);
      for (std::size_t b = 0; b < count_; ++b) {
        const typename Model::Linearised l =
            model_.linearise(kept_[index(b)], x_[b], x_[b + 1], &at_x[b]);
        d[b] += l.own;
        g[b] += l.own_g;
        d[b + 1] += l.next;
        g[b + 1] += l.next_g;
        s[b] = l.cross;
      }
      Cell cells[kBlocks];
      if (!ldlt_solve_chain(d, s, g, n, cells, dx, cov)) return Solve::kNotPositiveDefinite;
      for (std::size_t b = 0; b < n; ++b) sol_.cov[b] = cov[b];
      out->iterations = it + 1;
      const Scalar slack = Scalar(64) * eps * std::fmax(std::fabs(cost), Scalar(1));
      Scalar t = Scalar(1);
      bool accepted = false;
      for (int h = 0; h <= kLineSearchHalvings; ++h) {
        for (std::size_t b = 0; b < n; ++b) trial[b] = x_[b] + t * dx[b];
        const Scalar c = window_cost(trial, at_trial);
        if (std::isfinite(c) && c <= cost + slack) {
          accepted = true;
          cost = c;
          break;
        }
        t *= Scalar(0.5);
        ++out->halvings;
      }
      if (!accepted) {
        // No lower cost along the Gauss-Newton direction: stay at the last accepted point.
        out->step_rejected = true;
        break;
      }
      Scalar step = Scalar(0);
      for (std::size_t b = 0; b < n; ++b) {
        step = std::fmax(step, t * dx[b].cwiseAbs().maxCoeff());
        x_[b] = trial[b];
      }
      std::swap(at_x, at_trial);
      ++out->accepted_steps;
      out->cost[out->accepted_steps] = cost;
      out->last_step = step;
    }
    return check_window(n);
  }

  void low_speed_output(const GatedSample<Scalar>& gs, Output* out) {
    const Estimate<Scalar> e = low_speed_estimate(model_.constants(), gs);
    low_speed_ = e;
    out->newest = e;
    out->window_start = e;
    out->predicted = e;
    out->window_samples = 0;
  }

  EstimatorConfig<Scalar> cfg_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Mat prior_info_{};
  State prior_rhs_{};
  Kept kept_[Capacity]{};
  State x_[kBlocks]{};
  detail::WindowSolution<Scalar, kN, kBlocks, kRelinearise> sol_{};
  Estimate<Scalar> low_speed_{};  // the readout while the window is empty
  std::size_t head_{0};
  std::size_t count_{0};
  std::size_t length_{Capacity};
  bool configured_{false};
  // Last: a monitored model holds its ring (2.4 KB in float), and the members above stay within
  // the short load offsets (VFP loads reach 1 KB) that the step's hot loops use.
  Model model_{};
};

}  // namespace sideslip::core
