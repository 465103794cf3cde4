// Fixed-lag Gauss-Newton smoother on the single-track model with saturating
// axle forces (tyre_model.hpp), optionally with online cornering-stiffness
// adaptation. State per sample:
//   AdaptStiffness = false: x = [beta, r]                (N = 2)
//   AdaptStiffness = true:  x = [beta, r, s_f, s_r]      (N = 4)
// where s_f, s_r scale the [vehicle] stiffness (C_f s_f, C_r s_r), modelled as
// slowly varying: random walk s_k - s_{k-1} (sigma stiffness_walk per sample),
// prior s_0 = 1 (sigma stiffness_initial).
// Factors (forward Euler as bicycle_model.hpp, linear in the limit mu -> inf):
//   alpha_f = delta - beta - lf r / u,  alpha_r = -beta + lr r / u
//   F_f = D_f tanh(s_f C_f alpha_f / D_f), D_f = mu_f m g lr / L (rear alike)
//   dynamics: beta_k - beta_{k-1} - dt ((F_f + F_r)/(m u) - r)   (sigma_beta)
//             r_k - r_{k-1} - dt (lf F_f - lr F_r) / Jz          (sigma_r)
//             s_k - s_{k-1}                                       (stiffness_walk)
//   yaw rate: r_meas - r_k (sigma_yaw); lateral accel: a_meas - (F_f + F_r)/m (sigma_ay)
// The window is that of FixedLagSmoother's `marginal` mode (states s_0..s_M,
// s_M the prediction). Every step runs exactly `gauss_newton_iterations`
// (<= MaxIterations) Gauss-Newton iterations relinearising all factors of the
// window around the current solution (warm-started from the previous step's
// solution plus the model prediction of the new state), so the work per step
// is bounded for a fixed worst case. The state leaving the window is
// marginalised (Schur complement) at its current estimate into an
// information prior on the next one, stored with its linearisation point.
// For a linear model this is exact, and the smoother equals the linear one.
// Safety (docs/consistency-monitor.md): every Gauss-Newton step must lower the
// window cost (backtracking line search, step halved up to kLineSearchHalvings
// times, else the iteration stops at the last accepted point); a window whose
// solution is non-finite or has |beta| above divergence_beta_rad is flagged
// kStatusDiverged and restarted on the linear tyre model for fallback_samples
// steps; a consistency monitor (windowed NIS of the yaw-rate and a_y
// innovations against a chi-square bound, and a plausibility gate on |beta|
// and on its drift against the kinematic rate a_y/u - r) sets
// kStatusModelMismatch and inflates sigma_beta.
// Fixed capacities, no heap, no exceptions, no virtual calls.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/block_ldlt.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/input_gate.hpp"
#include "sideslip/core/status.hpp"
#include "sideslip/core/tyre_model.hpp"

namespace sideslip::core {

// Consistency monitor and divergence detection of the saturating smoother
// (docs/consistency-monitor.md: the rules and on what data the values were chosen).
template <typename Scalar>
struct SaturatingMonitorConfig : ConsistencyMonitorConfig<Scalar> {
  // |beta| of any window state beyond this: diverged (a car at 0.5 rad is spinning; the
  // run-off along the flat of tanh passes it).
  Scalar divergence_beta_rad{Scalar(0.5)};
  // After a divergence, this many steps on the linear tyre model (mu -> 1e12).
  int fallback_samples{100};
};

template <typename Scalar>
struct SaturatingConfig {
  Scalar front_mu{Scalar(1)};  // peak force / static axle load
  Scalar rear_mu{Scalar(1)};
  int gauss_newton_iterations{3};
  Scalar stiffness_walk{Scalar(1e-4)};    // adaptive: sigma of s_k - s_{k-1}
  Scalar stiffness_initial{Scalar(0.1)};  // adaptive: sigma of the prior s_0 = 1
  // The accelerometer reads a_y cos(phi) + g sin(phi) with body roll
  // phi = k a_y: to first order gain = 1 + g k times the true a_y. Without it
  // a saturating model cannot explain a reading above mu g at all.
  Scalar lateral_accel_gain{Scalar(1)};
  // Model-mismatch term: the axle forces are known to within
  //   e = k1 a + k2 a^2 / g   (m/s^2 of lateral acceleration), a = |a_y measured|
  // (k1: a relative error, e.g. load transfer; k2: one that grows towards the
  // peak, as the tanh-vs-real tyre shape error does). Per sample:
  //   sigma_ay^2   = sigma_ay0^2   + e^2
  //   sigma_beta^2 = sigma_beta0^2 + (dt e / u)^2
  //   sigma_r^2    = sigma_r0^2    + (dt m e sqrt(2) lf lr / (L Jz))^2
  // (static load split of the force m e; independent front/rear errors).
  // Both 0: the constant sigmas of EstimatorConfig::noise.
  Scalar force_error_fraction{Scalar(0)};   // k1
  Scalar force_error_quadratic{Scalar(0)};  // k2
  SaturatingMonitorConfig<Scalar> monitor{};
};

template <typename Scalar>
ParamCheck validate(const SaturatingConfig<Scalar>& c, int max_iterations) {
  const auto mu_ok = [](Scalar mu) {
    return std::isfinite(mu) && mu > Scalar(0) && mu <= Scalar(1e12);
  };
  if (!mu_ok(c.front_mu)) return {"front_mu", "must be finite, > 0 and <= 1e12"};
  if (!mu_ok(c.rear_mu)) return {"rear_mu", "must be finite, > 0 and <= 1e12"};
  if (c.gauss_newton_iterations < 1 || c.gauss_newton_iterations > max_iterations) {
    return {"gauss_newton_iterations", "must be in 1..MaxIterations"};
  }
  if (!detail::sigma_ok(c.stiffness_walk)) return {"stiffness_walk", "must be finite and > 0"};
  if (!detail::sigma_ok(c.stiffness_initial)) {
    return {"stiffness_initial", "must be finite and > 0"};
  }
  if (!(std::isfinite(c.force_error_fraction) && c.force_error_fraction >= Scalar(0) &&
        c.force_error_fraction <= Scalar(1))) {
    return {"force_error_fraction", "must be in [0, 1]"};
  }
  if (!(std::isfinite(c.force_error_quadratic) && c.force_error_quadratic >= Scalar(0) &&
        c.force_error_quadratic <= Scalar(1))) {
    return {"force_error_quadratic", "must be in [0, 1]"};
  }
  if (!(std::isfinite(c.lateral_accel_gain) && c.lateral_accel_gain >= Scalar(0.5) &&
        c.lateral_accel_gain <= Scalar(2))) {
    return {"lateral_accel_gain", "must be in [0.5, 2]"};
  }
  const SaturatingMonitorConfig<Scalar>& mc = c.monitor;
  const ParamCheck mon = validate(static_cast<const ConsistencyMonitorConfig<Scalar>&>(mc));
  if (!mon.ok()) return mon;
  const auto in = [](Scalar v, Scalar lo, Scalar hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
  };
  if (!in(mc.divergence_beta_rad, Scalar(0.1), Scalar(3.2))) {
    return {"divergence_beta_rad", "must be in [0.1, 3.2]"};
  }

  if (mc.fallback_samples < 0 || mc.fallback_samples > 100000) {
    return {"fallback_samples", "must be in 0..100000"};
  }
  return {};
}

// Physical constants of the nonlinear factors, computed once.
template <typename Scalar>
struct SaturatingModel {
  Scalar mass_kg{0};
  Scalar yaw_inertia_kgm2{0};
  Scalar lf_m{0};
  Scalar lr_m{0};
  Scalar dt_s{0};
  Scalar lateral_accel_gain{1};
  AxleTyre<Scalar> front{};
  AxleTyre<Scalar> rear{};

  static SaturatingModel make(const EstimatorConfig<Scalar>& cfg,
                              const SaturatingConfig<Scalar>& sc) {
    const VehicleParams<Scalar>& p = cfg.vehicle;
    SaturatingModel m;
    m.mass_kg = p.mass_kg;
    m.yaw_inertia_kgm2 = p.yaw_inertia_kgm2;
    m.lf_m = p.cog_to_front_axle_m;
    m.lr_m = p.cog_to_rear_axle_m;
    m.dt_s = cfg.sample_period_s;
    m.lateral_accel_gain = sc.lateral_accel_gain;
    const Scalar l = m.lf_m + m.lr_m;
    const Scalar g = Scalar(kStandardGravityMps2);
    m.front.stiffness_npr = p.cornering_stiffness_front_npr;
    m.rear.stiffness_npr = p.cornering_stiffness_rear_npr;
    m.front.peak_force_n = sc.front_mu * p.mass_kg * g * m.lr_m / l;
    m.rear.peak_force_n = sc.rear_mu * p.mass_kg * g * m.lf_m / l;
    return m;
  }
};

// Axle forces at state x (N = 2 or 4) and their gradients with respect to x.
template <typename Scalar, int N>
struct AxleForces {
  Scalar front_n{0};
  Scalar rear_n{0};
  Eigen::Matrix<Scalar, 1, N> d_front;
  Eigen::Matrix<Scalar, 1, N> d_rear;
};

template <typename Scalar, int N>
AxleForces<Scalar, N> axle_forces(const SaturatingModel<Scalar>& m,
                                  const Eigen::Matrix<Scalar, N, 1>& x, Scalar speed_mps,
                                  Scalar steering_rad) {
  static_assert(N == 2 || N == 4, "state is [beta, r] or [beta, r, s_f, s_r]");
  const Scalar inv_u = Scalar(1) / speed_mps;
  const Scalar alpha_f = steering_rad - x(0) - m.lf_m * x(1) * inv_u;
  const Scalar alpha_r = -x(0) + m.lr_m * x(1) * inv_u;
  Scalar sf = Scalar(1);
  Scalar sr = Scalar(1);
  if constexpr (N == 4) {
    sf = x(2);
    sr = x(3);
  }
  const AxleForce<Scalar> ff = axle_force(m.front, alpha_f, sf);
  const AxleForce<Scalar> fr = axle_force(m.rear, alpha_r, sr);
  AxleForces<Scalar, N> a;
  a.front_n = ff.force_n;
  a.rear_n = fr.force_n;
  a.d_front.setZero();
  a.d_rear.setZero();
  a.d_front(0) = -ff.d_alpha;
  a.d_front(1) = -ff.d_alpha * m.lf_m * inv_u;
  a.d_rear(0) = -fr.d_alpha;
  a.d_rear(1) = fr.d_alpha * m.lr_m * inv_u;
  if constexpr (N == 4) {
    a.d_front(2) = ff.d_scale;
    a.d_rear(3) = fr.d_scale;
  }
  return a;
}

// Per-factor sigmas of the window.
template <typename Scalar>
struct SaturatingNoise {
  Scalar beta_dynamics_rad;
  Scalar yaw_rate_dynamics_radps;
  Scalar stiffness_walk;
  Scalar yaw_rate_meas_radps;
  Scalar lateral_accel_mps2;
};

// Dynamics factor k-1 -> k, whitened: e = W (x_next - f(x_prev, u, delta)).
template <typename Scalar, int N>
void saturating_dynamics_factor(const SaturatingModel<Scalar>& m, const SaturatingNoise<Scalar>& n,
                                const Eigen::Matrix<Scalar, N, 1>& x_prev,
                                const Eigen::Matrix<Scalar, N, 1>& x_next, Scalar speed_prev_mps,
                                Scalar steering_prev_rad, Eigen::Matrix<Scalar, N, 1>* residual,
                                Eigen::Matrix<Scalar, N, N>* jac_prev,
                                Eigen::Matrix<Scalar, N, N>* jac_next) {
  const AxleForces<Scalar, N> f =
      axle_forces<Scalar, N>(m, x_prev, speed_prev_mps, steering_prev_rad);
  const Scalar dt = m.dt_s;
  const Scalar k_beta = dt / (m.mass_kg * speed_prev_mps);
  const Scalar k_yaw = dt / m.yaw_inertia_kgm2;
  Eigen::Matrix<Scalar, N, 1> w;
  w(0) = Scalar(1) / n.beta_dynamics_rad;
  w(1) = Scalar(1) / n.yaw_rate_dynamics_radps;
  if constexpr (N == 4) {
    w(2) = Scalar(1) / n.stiffness_walk;
    w(3) = w(2);
  }
  if (residual != nullptr) {
    const Scalar pred_beta = x_prev(0) + (k_beta * (f.front_n + f.rear_n) - dt * x_prev(1));
    const Scalar pred_r = x_prev(1) + k_yaw * (m.lf_m * f.front_n - m.lr_m * f.rear_n);
    (*residual)(0) = w(0) * (x_next(0) - pred_beta);
    (*residual)(1) = w(1) * (x_next(1) - pred_r);
    if constexpr (N == 4) {
      (*residual)(2) = w(2) * (x_next(2) - x_prev(2));
      (*residual)(3) = w(3) * (x_next(3) - x_prev(3));
    }
  }
  if (jac_prev != nullptr) {
    // -W d f / d x_prev
    Eigen::Matrix<Scalar, N, N> df = Eigen::Matrix<Scalar, N, N>::Identity();
    for (int j = 0; j < N; ++j) {
      df(0, j) += k_beta * (f.d_front(j) + f.d_rear(j));
      df(1, j) += k_yaw * (m.lf_m * f.d_front(j) - m.lr_m * f.d_rear(j));
    }
    df(0, 1) -= dt;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < N; ++j) (*jac_prev)(i, j) = -w(i) * df(i, j);
    }
  }
  if (jac_next != nullptr) *jac_next = w.asDiagonal();
}

// Lateral-acceleration factor: e = w (a_meas - gain (F_f + F_r) / m).
template <typename Scalar, int N>
void saturating_lateral_accel_factor(const SaturatingModel<Scalar>& m,
                                     const Eigen::Matrix<Scalar, N, 1>& x,
                                     Scalar lateral_accel_mps2, Scalar speed_mps,
                                     Scalar steering_rad, Scalar sigma_mps2, Scalar* residual,
                                     Eigen::Matrix<Scalar, 1, N>* jac) {
  const AxleForces<Scalar, N> f = axle_forces<Scalar, N>(m, x, speed_mps, steering_rad);
  const Scalar w = Scalar(1) / sigma_mps2;
  const Scalar inv_m = m.lateral_accel_gain / m.mass_kg;
  if (residual != nullptr) *residual = w * (lateral_accel_mps2 - (f.front_n + f.rear_n) * inv_m);
  if (jac != nullptr) {
    for (int j = 0; j < N; ++j) (*jac)(j) = -w * (f.d_front(j) + f.d_rear(j)) * inv_m;
  }
}

template <typename Scalar, int MaxIterations = 8>
struct SaturatingOutput {
  Status status{kStatusNoEstimate};
  std::size_t window_samples{0};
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
};

template <typename Scalar, std::size_t WindowLength = 5, bool AdaptStiffness = false,
          int MaxIterations = 8>
class SaturatingFixedLagSmoother {
  static_assert(WindowLength >= 1 && WindowLength <= 64, "window capacity is bounded");
  static_assert(MaxIterations >= 1 && MaxIterations <= 32, "iteration cap is bounded");

 public:
  static constexpr int kN = AdaptStiffness ? 4 : 2;
  static constexpr std::size_t kBlocks = WindowLength + 1;
  static constexpr int kMaxIterations = MaxIterations;
  static constexpr int kLineSearchHalvings = 6;
  using Output = SaturatingOutput<Scalar, MaxIterations>;
  using Mat = Eigen::Matrix<Scalar, kN, kN>;
  using Vec = Eigen::Matrix<Scalar, kN, 1>;
  using State = Vec;  // state_at_lag's (as FixedLagWindow::State)
  using Row = Eigen::Matrix<Scalar, 1, kN>;

  // window_length is M, 1 .. WindowLength (the capacity): one instantiation serves every
  // length, as FixedLagWindow.
  Status configure(const EstimatorConfig<Scalar>& cfg, const SaturatingConfig<Scalar>& sc,
                   std::size_t window_length = WindowLength) {
    check_ = validate(cfg);
    if (check_.ok()) check_ = validate(sc, MaxIterations);
    if (check_.ok() && (window_length < 1 || window_length > WindowLength)) {
      check_ = {"window_length", "must be 1 .. the window's capacity"};
    }
    if (check_.ok() && AdaptStiffness && !std::is_same_v<Scalar, double>) {
      // Measured: float differs from double by 4.5e-3 rad of beta on a saturating drive
      // (the stiffness scales are weakly observable; tests/core/test_nonlinear_smoother.cpp).
      check_ = {"adapt_stiffness", "needs double: in float beta is off by ~4.5e-3 rad"};
    }
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    sc_ = sc;
    length_ = window_length;
    model_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    sat_ = SaturatingModel<Scalar>::make(cfg, sc);
    SaturatingConfig<Scalar> lin = sc;
    lin.front_mu = Scalar(1e12);  // tanh(C a / D) D = C a to rounding: the linear model
    lin.rear_mu = Scalar(1e12);
    sat_linear_ = SaturatingModel<Scalar>::make(cfg, lin);
    noise_.beta_dynamics_rad = cfg.noise.beta_dynamics_rad;
    noise_.yaw_rate_dynamics_radps = cfg.noise.yaw_rate_dynamics_radps;
    noise_.stiffness_walk = sc.stiffness_walk;
    noise_.yaw_rate_meas_radps = cfg.noise.yaw_rate_meas_radps;
    noise_.lateral_accel_mps2 = cfg.noise.lateral_accel_mps2;
    reset();
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }

  void reset() {
    gate_.reset();
    restart_window();
    reset_monitor();
    fallback_left_ = 0;
  }

  Output step(const Sample<Scalar>& in) {
    Output out;
    if (!configured_) {
      out.status = kStatusInvalidConfig | kStatusNoEstimate;
      return out;
    }
    const GatedSample<Scalar> gs = gate_.gate(cfg_.limits, in);
    out.status = gs.status;
    sigma_inflation_ = Scalar(1);
    sigma_floor_rad_ = Scalar(0);
    if (!gs.fuse) {
      restart_window();
      reset_monitor();
      kinematic_ = low_speed_estimate(model_, gs);
      return out;
    }
    if (fallback_left_ > 0) --fallback_left_;
    if (count_ == length_) slide();
    append(gs);
    const Scalar nis_sample = innovation_nis(&nis_dof_sample_);
    GaussNewton r = gauss_newton(&out);
    if (r == GaussNewton::kDiverged) {
      // Restart on the linear tyre model (it cannot run off along a flat tanh).
      out.status |= kStatusDiverged | kStatusRestarted;
      fallback_left_ = sc_.monitor.fallback_samples;
      restart_window();
      append(gs);
      r = gauss_newton(&out);
    }
    if (r == GaussNewton::kNotPositiveDefinite) {
      // Never emit garbage: restart from the initial prior with this sample.
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart_window();
      append(gs);
      r = gauss_newton(&out);
    }
    if (r != GaussNewton::kOk) {
      restart_window();
      out.status |= kStatusNoEstimate;
      if (r == GaussNewton::kDiverged) out.status |= kStatusDiverged;
      return out;
    }
    if (count_ < length_) out.status |= kStatusWarmingUp;
    out.window_samples = count_;
    if (sc_.monitor.enabled) monitor(gs, nis_sample, &out);
    return out;
  }

  // After a step: the estimate `lag` samples back (false if not in the window); with the
  // window empty, lag 0 is the low-speed estimate (FixedLagWindow::estimate_at_lag).
  bool estimate_at_lag(std::size_t lag, Estimate<Scalar>* e) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      *e = kinematic_;
      return true;
    }
    if (lag >= count_) return false;
    const std::size_t b = count_ - 1 - lag;
    e->state.beta_rad = x_[b](0);
    e->state.yaw_rate_radps = x_[b](1);
    // Inflated by the monitor's verdict of the last step (1 and 0 when consistent).
    const Scalar sd = std::sqrt(cov_[b](0, 0)) * sigma_inflation_;
    e->beta_sigma_rad = std::sqrt(sd * sd + sigma_floor_rad_ * sigma_floor_rad_);
    return true;
  }

  // The whole state `lag` samples back: [beta, r] or, adapting, [beta, r, s_f, s_r] (the
  // stiffness scales). With the window empty, lag 0 is the low-speed [beta, r] and the
  // prior's scales (1).
  bool state_at_lag(std::size_t lag, Vec* x) const {
    if (count_ == 0) {
      if (lag != 0) return false;
      *x = prior_point_;
      (*x)(0) = kinematic_.state.beta_rad;
      (*x)(1) = kinematic_.state.yaw_rate_radps;
      return true;
    }
    if (lag >= count_) return false;
    *x = x_[count_ - 1 - lag];
    return true;
  }

  std::size_t window_samples() const { return count_; }
  std::size_t window_length() const { return length_; }

  // Read access for independent checks of the cost (tests): window states x_0..x_count
  // and the information prior on x_0 (cost 0.5 d^T Info d - rhs^T d, d = x_0 - point).
  const Vec& window_state(std::size_t b) const { return x_[b]; }
  const Mat& prior_information() const { return prior_info_; }
  const Vec& prior_rhs() const { return prior_rhs_; }
  const Vec& prior_point() const { return prior_point_; }
  bool in_linear_fallback() const { return fallback_left_ > 0; }

 private:
  enum class GaussNewton { kOk, kNotPositiveDefinite, kDiverged };

  struct Stored {
    Scalar speed_mps{0};
    Scalar steering_rad{0};
    Scalar lateral_accel_mps2{0};
    Scalar yaw_rate_radps{0};
    bool use_yaw_rate{false};
    bool use_lateral_accel{false};
  };

  // Normal-equation pieces of one sample's factors at the current window
  // solution: measurements on x_b, dynamics x_b -> x_{b+1}. H dx = g.
  struct Linearised {
    Mat own;    // on (b, b): measurements + dynamics J_prev^T J_prev
    Vec own_g;  // on b
    Mat next;   // on (b+1, b+1): J_next^T J_next
    Vec next_g;
    Mat cross;  // on (b+1, b): J_next^T J_prev
  };

  // The tyre model in use: the saturating one, or the linear one after a divergence.
  const SaturatingModel<Scalar>& tyres() const { return fallback_left_ > 0 ? sat_linear_ : sat_; }

  // The sigmas of sample s's factors (force_error_fraction above).
  SaturatingNoise<Scalar> sample_noise(const Stored& s) const {
    SaturatingNoise<Scalar> n = noise_;
    const Scalar k1 = sc_.force_error_fraction;
    const Scalar k2 = sc_.force_error_quadratic;
    if ((k1 > Scalar(0) || k2 > Scalar(0)) && s.use_lateral_accel) {
      const Scalar ay = std::fabs(s.lateral_accel_mps2);
      const Scalar a = k1 * ay + k2 * ay * ay / Scalar(kStandardGravityMps2);
      const Scalar l = sat_.lf_m + sat_.lr_m;
      const Scalar eb = sat_.dt_s * a / s.speed_mps;
      const Scalar er = sat_.dt_s * sat_.mass_kg * a * Scalar(1.41421356237309504880) * sat_.lf_m *
                        sat_.lr_m / (l * sat_.yaw_inertia_kgm2);
      n.lateral_accel_mps2 = std::sqrt(n.lateral_accel_mps2 * n.lateral_accel_mps2 + a * a);
      n.beta_dynamics_rad = std::sqrt(n.beta_dynamics_rad * n.beta_dynamics_rad + eb * eb);
      n.yaw_rate_dynamics_radps =
          std::sqrt(n.yaw_rate_dynamics_radps * n.yaw_rate_dynamics_radps + er * er);
    }
    return n;
  }

  Linearised linearise(const Stored& s, const Vec& xb, const Vec& xn) const {
    const SaturatingNoise<Scalar> noise = sample_noise(s);
    Linearised l;
    l.own.setZero();
    l.own_g.setZero();
    if (s.use_yaw_rate) {
      const Scalar w = Scalar(1) / noise.yaw_rate_meas_radps;
      Row j = Row::Zero();
      j(1) = -w;
      const Scalar e = w * (s.yaw_rate_radps - xb(1));
      l.own.noalias() += j.transpose() * j;
      l.own_g.noalias() -= j.transpose() * e;
    }
    if (s.use_lateral_accel) {
      Scalar e;
      Row j;
      saturating_lateral_accel_factor<Scalar, kN>(tyres(), xb, s.lateral_accel_mps2, s.speed_mps,
                                                  s.steering_rad, noise.lateral_accel_mps2, &e, &j);
      l.own.noalias() += j.transpose() * j;
      l.own_g.noalias() -= j.transpose() * e;
    }
    Vec e;
    Mat jp;
    Mat jn;
    saturating_dynamics_factor<Scalar, kN>(tyres(), noise, xb, xn, s.speed_mps, s.steering_rad, &e,
                                           &jp, &jn);
    l.own.noalias() += jp.transpose() * jp;
    l.own_g.noalias() -= jp.transpose() * e;
    l.next.noalias() = jn.transpose() * jn;
    l.next_g.noalias() = -(jn.transpose() * e);
    l.cross.noalias() = jn.transpose() * jp;
    return l;
  }

  // Model prediction of the next state from x with sample s (warm start).
  Vec predict(const Vec& x, const Stored& s) const {
    const Vec zero = Vec::Zero();
    Vec e;
    saturating_dynamics_factor<Scalar, kN>(tyres(), noise_, x, zero, s.speed_mps, s.steering_rad,
                                           &e, nullptr, nullptr);
    // e = W (0 - f(x)) -> f(x) = -e / w
    Vec p;
    p(0) = -e(0) * noise_.beta_dynamics_rad;
    p(1) = -e(1) * noise_.yaw_rate_dynamics_radps;
    if constexpr (AdaptStiffness) {
      p(2) = x(2);
      p(3) = x(3);
    }
    return p;
  }

  void append(const GatedSample<Scalar>& gs) {
    Stored st;
    st.speed_mps = gs.sample.speed_mps;
    st.steering_rad = gs.sample.steering_angle_rad;
    st.lateral_accel_mps2 = gs.sample.lateral_accel_mps2;
    st.yaw_rate_radps = gs.sample.yaw_rate_radps;
    st.use_yaw_rate = gs.use_yaw_rate;
    st.use_lateral_accel = gs.use_lateral_accel;
    samples_[count_] = st;
    x_[count_ + 1] = predict(x_[count_], st);
    ++count_;
  }

  void restart_window() {
    count_ = 0;
    kinematic_ = {};  // readout while empty: zeros unless the step was low speed
    const Scalar w = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior);
    prior_info_.setZero();
    prior_info_(0, 0) = w;
    prior_info_(1, 1) = w;
    prior_rhs_.setZero();
    prior_point_.setZero();
    if constexpr (AdaptStiffness) {
      const Scalar ws = Scalar(1) / (sc_.stiffness_initial * sc_.stiffness_initial);
      prior_info_(2, 2) = ws;
      prior_info_(3, 3) = ws;
      prior_point_(2) = Scalar(1);
      prior_point_(3) = Scalar(1);
    }
    for (std::size_t b = 0; b < kBlocks; ++b) {
      x_[b] = prior_point_;
      cov_[b].setZero();
    }
  }

  // Gradient side of the prior at x: rhs - Info (x - point).
  Vec prior_gradient(const Vec& x) const { return prior_rhs_ - prior_info_ * (x - prior_point_); }

  // Marginalise s_0 at the current estimates into an information prior on s_1: the
  // elimination of block 0 and the Schur step of block 1 (block_ldlt.hpp).
  void slide() {
    const Linearised l = linearise(samples_[0], x_[0], x_[1]);
    const Mat a00 = prior_info_ + l.own;
    const Vec g0 = prior_gradient(x_[0]) + l.own_g;
    LdltCell<Scalar, kN> c0;
    if (!ldlt_forward_first(a00, g0, &c0)) {
      restart_window();
      return;
    }
    Scalar p[LdltCell<Scalar, kN>::kPacked];
    Scalar y[kBlockDim<kN>];
    ldlt_schur(&c0, l.next, l.cross, l.next_g, p, y);
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) prior_info_(i, j) = p[LdltCell<Scalar, kN>::at(i, j)];
      prior_rhs_(i) = y[i];
    }
    prior_point_ = x_[1];
    for (std::size_t b = 0; b + 1 < count_; ++b) samples_[b] = samples_[b + 1];
    for (std::size_t b = 0; b < count_; ++b) {
      x_[b] = x_[b + 1];
      cov_[b] = cov_[b + 1];
    }
    --count_;
  }

  // Half the squared whitened residuals of sample s's factors at (xb, xn).
  Scalar sample_cost(const Stored& s, const Vec& xb, const Vec& xn) const {
    const SaturatingNoise<Scalar> noise = sample_noise(s);
    Scalar c = Scalar(0);
    if (s.use_yaw_rate) {
      const Scalar e = (s.yaw_rate_radps - xb(1)) / noise.yaw_rate_meas_radps;
      c += e * e;
    }
    if (s.use_lateral_accel) {
      Scalar e;
      saturating_lateral_accel_factor<Scalar, kN>(tyres(), xb, s.lateral_accel_mps2, s.speed_mps,
                                                  s.steering_rad, noise.lateral_accel_mps2, &e,
                                                  nullptr);
      c += e * e;
    }
    Vec e;
    saturating_dynamics_factor<Scalar, kN>(tyres(), noise, xb, xn, s.speed_mps, s.steering_rad, &e,
                                           nullptr, nullptr);
    c += e.squaredNorm();
    return Scalar(0.5) * c;
  }

  // The cost whose gradient is -g of the normal equations: prior + every factor.
  Scalar window_cost(const Vec* x) const {
    const Vec d = x[0] - prior_point_;
    Scalar c = Scalar(0.5) * d.dot(prior_info_ * d) - prior_rhs_.dot(d);
    for (std::size_t b = 0; b < count_; ++b) c += sample_cost(samples_[b], x[b], x[b + 1]);
    return c;
  }

  // Non-finite: as a failed factorisation; |beta| beyond the bound: diverged.
  GaussNewton check_window(const Vec* x, std::size_t n) const {
    for (std::size_t b = 0; b < n; ++b) {
      if (!x[b].allFinite()) return GaussNewton::kNotPositiveDefinite;
    }
    if (!sc_.monitor.enabled) return GaussNewton::kOk;
    for (std::size_t b = 0; b < n; ++b) {
      if (std::fabs(x[b](0)) > sc_.monitor.divergence_beta_rad) return GaussNewton::kDiverged;
    }
    return GaussNewton::kOk;
  }

  GaussNewton gauss_newton(Output* out) {
    const std::size_t n = count_ + 1;
    Mat d[kBlocks];
    Mat s[kBlocks];
    Vec g[kBlocks];
    Vec dx[kBlocks];
    Mat cov[kBlocks];
    Vec trial[kBlocks];
    // Rounding slack of the descent test: a step that changes the cost by rounding only is
    // accepted, so an exactly linear model keeps the plain Gauss-Newton iterates.
    const Scalar eps = std::numeric_limits<Scalar>::epsilon();
    Scalar cost = window_cost(x_);
    out->cost[0] = cost;
    out->accepted_steps = 0;
    out->halvings = 0;
    out->step_rejected = false;
    for (int it = 0; it < sc_.gauss_newton_iterations; ++it) {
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
        const Linearised l = linearise(samples_[b], x_[b], x_[b + 1]);
        d[b] += l.own;
        g[b] += l.own_g;
        d[b + 1] += l.next;
        g[b + 1] += l.next_g;
        s[b] = l.cross;
      }
      LdltCell<Scalar, kN> cells[kBlocks];
      if (!ldlt_solve_chain(d, s, g, n, cells, dx, cov)) return GaussNewton::kNotPositiveDefinite;
      for (std::size_t b = 0; b < n; ++b) cov_[b] = cov[b];
      out->iterations = it + 1;
      const Scalar slack = Scalar(64) * eps * std::fmax(std::fabs(cost), Scalar(1));
      Scalar t = Scalar(1);
      bool accepted = false;
      for (int h = 0; h <= kLineSearchHalvings; ++h) {
        for (std::size_t b = 0; b < n; ++b) trial[b] = x_[b] + t * dx[b];
        const Scalar c = window_cost(trial);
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
      ++out->accepted_steps;
      out->cost[out->accepted_steps] = cost;
      out->last_step = step;
    }
    return check_window(x_, n);
  }

  void reset_monitor() { mon_.reset(); }

  // NIS of the newest sample's yaw-rate and a_y innovations against the state predicted by
  // the previous solve (x and cov of block count_-1 before this step's iterations):
  // v^T (H P H^T + R)^-1 v. 0 with *dof = 0 when there is no prediction (window start).
  Scalar innovation_nis(int* dof) const {
    *dof = 0;
    // A window of one never holds a prediction (and GCC's -Warray-bounds cannot see count_ <= 1).
    if (WindowLength < 2 || count_ < 2) return Scalar(0);
    const std::size_t b = count_ - 1;
    const Stored& st = samples_[b];
    const SaturatingNoise<Scalar> noise = sample_noise(st);
    const Vec& x = x_[b];
    const Mat& p = cov_[b];
    Scalar v[2] = {Scalar(0), Scalar(0)};
    Row h[2] = {Row::Zero(), Row::Zero()};
    Scalar r[2] = {Scalar(0), Scalar(0)};
    int m = 0;
    if (st.use_yaw_rate) {
      v[m] = st.yaw_rate_radps - x(1);
      h[m](1) = Scalar(1);
      r[m] = noise.yaw_rate_meas_radps * noise.yaw_rate_meas_radps;
      ++m;
    }
    if (st.use_lateral_accel) {
      Scalar e;
      Row j;
      saturating_lateral_accel_factor<Scalar, kN>(tyres(), x, st.lateral_accel_mps2, st.speed_mps,
                                                  st.steering_rad, Scalar(1), &e, &j);
      v[m] = e;
      h[m] = -j;
      r[m] = noise.lateral_accel_mps2 * noise.lateral_accel_mps2;
      ++m;
    }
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

  // The consistency monitor after a successful step: windowed NIS and the plausibility gate
  // on the lag-0 estimate. Sets kStatusModelMismatch and the sigma inflation.
  void monitor(const GatedSample<Scalar>& gs, Scalar nis_sample, Output* out) {
    const SaturatingMonitorConfig<Scalar>& mc = sc_.monitor;
    MonitorInput<Scalar> in = monitor_input(gs, x_[count_ - 1](0), x_[count_ - 1](1),
                                            std::isfinite(nis_sample) ? nis_sample : Scalar(0),
                                            nis_dof_sample_, sat_.lateral_accel_gain);
    if (count_ >= 2) {
      // The newest transition's whitened dynamics residuals after the fit: the yaw-moment and
      // slip balance that the measurements alone cannot check (post-fit, so conservative).
      const std::size_t b = count_ - 2;
      Vec e;
      saturating_dynamics_factor<Scalar, kN>(tyres(), sample_noise(samples_[b]), x_[b], x_[b + 1],
                                             samples_[b].speed_mps, samples_[b].steering_rad, &e,
                                             nullptr, nullptr);
      const Scalar r2 = e(0) * e(0) + e(1) * e(1);
      if (std::isfinite(r2)) {
        in.nis += r2;
        in.dof += 2;
      }
    }
    const MonitorVerdict<Scalar> v = mon_.step(mc, in, sat_.dt_s, sat_.lr_m);
    out->nis_window = v.nis_window;
    out->nis_dof = v.nis_dof;
    out->nis_bound = v.nis_bound;
    if (v.mismatch) out->status |= kStatusModelMismatch;
    sigma_inflation_ = v.sigma_inflation;
    sigma_floor_rad_ = v.sigma_floor_rad;
    out->sigma_inflation = v.sigma_inflation;
    out->sigma_floor_rad = v.sigma_floor_rad;
  }

  EstimatorConfig<Scalar> cfg_{};
  SaturatingConfig<Scalar> sc_{};
  ModelConstants<Scalar> model_{};
  SaturatingModel<Scalar> sat_{};
  SaturatingModel<Scalar> sat_linear_{};
  SaturatingNoise<Scalar> noise_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Mat prior_info_{};
  Vec prior_rhs_{};
  Vec prior_point_{};
  Stored samples_[WindowLength]{};
  Vec x_[kBlocks]{};
  Mat cov_[kBlocks]{};
  Estimate<Scalar> kinematic_{};
  std::size_t count_{0};
  std::size_t length_{WindowLength};
  ConsistencyMonitor<Scalar> mon_{};
  int nis_dof_sample_{0};
  int fallback_left_{0};
  Scalar sigma_inflation_{1};
  Scalar sigma_floor_rad_{0};
  bool configured_{false};
};

}  // namespace sideslip::core
