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
// The window is the one fixed-lag window (fixed_lag_window.hpp, its relinearising path:
// states s_0..s_M, s_M the prediction); this file is its model policy. Every step runs exactly
// `gauss_newton_iterations` (<= MaxIterations) Gauss-Newton iterations relinearising all
// factors of the window around the current solution (warm-started from the previous step's
// solution plus the model prediction of the new state), so the work per step is bounded for a
// fixed worst case. The state leaving the window is marginalised (Schur complement) at its
// current estimate into an information prior on the next one, stored with its linearisation
// point. For a linear model this is exact, and the smoother equals the linear one.
// Safety (docs/consistency-monitor.md): every Gauss-Newton step must lower the
// window cost (backtracking line search, step halved up to FixedLagWindow::kLineSearchHalvings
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
#include <type_traits>

#include <Eigen/Core>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/block_ldlt.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/fixed_lag_window.hpp"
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

// The saturating smoother's friction gate (ConsistencyMonitorConfig: how it was chosen). Its
// tanh model over-reads |beta| where the believed mu is below the car's, from well below the
// limit on the training seeds, so it needs the longest hold.
template <typename Scalar>
SaturatingMonitorConfig<Scalar> saturating_monitor_defaults() {
  SaturatingMonitorConfig<Scalar> mc{};
  mc.friction_utilisation = Scalar(0.5);
  mc.friction_hold_samples = 100;
  return mc;
}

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
  SaturatingMonitorConfig<Scalar> monitor{saturating_monitor_defaults<Scalar>()};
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
  if (!detail::sigma_ok(c.stiffness_walk)) return {"stiffness_walk", "must be in [1e-9, 1e8)"};
  if (!detail::sigma_ok(c.stiffness_initial)) {
    return {"stiffness_initial", "must be in [1e-9, 1e8)"};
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

// Dynamics factor k-1 -> k, whitened: e = W (x_next - f(x_prev, u, delta)), given the axle
// forces f at x_prev (axle_forces of x_prev, speed_prev_mps and its steering): a sample's
// a_y factor needs the same forces, and the tyre model is most of a saturating step's cost
// on the M4F, so the window computes them once per sample (bit for bit the same numbers).
template <typename Scalar, int N>
void saturating_dynamics_factor(const SaturatingModel<Scalar>& m, const SaturatingNoise<Scalar>& n,
                                const AxleForces<Scalar, N>& f,
                                const Eigen::Matrix<Scalar, N, 1>& x_prev,
                                const Eigen::Matrix<Scalar, N, 1>& x_next, Scalar speed_prev_mps,
                                Eigen::Matrix<Scalar, N, 1>* residual,
                                Eigen::Matrix<Scalar, N, N>* jac_prev,
                                Eigen::Matrix<Scalar, N, N>* jac_next) {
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

// The same, computing the forces at x_prev.
template <typename Scalar, int N>
void saturating_dynamics_factor(const SaturatingModel<Scalar>& m, const SaturatingNoise<Scalar>& n,
                                const Eigen::Matrix<Scalar, N, 1>& x_prev,
                                const Eigen::Matrix<Scalar, N, 1>& x_next, Scalar speed_prev_mps,
                                Scalar steering_prev_rad, Eigen::Matrix<Scalar, N, 1>* residual,
                                Eigen::Matrix<Scalar, N, N>* jac_prev,
                                Eigen::Matrix<Scalar, N, N>* jac_next) {
  saturating_dynamics_factor<Scalar, N>(
      m, n, axle_forces<Scalar, N>(m, x_prev, speed_prev_mps, steering_prev_rad), x_prev, x_next,
      speed_prev_mps, residual, jac_prev, jac_next);
}

// Lateral-acceleration factor: e = w (a_meas - gain (F_f + F_r) / m), given the axle forces f
// at the sample's state.
template <typename Scalar, int N>
void saturating_lateral_accel_factor(const SaturatingModel<Scalar>& m,
                                     const AxleForces<Scalar, N>& f, Scalar lateral_accel_mps2,
                                     Scalar sigma_mps2, Scalar* residual,
                                     Eigen::Matrix<Scalar, 1, N>* jac) {
  const Scalar w = Scalar(1) / sigma_mps2;
  const Scalar inv_m = m.lateral_accel_gain / m.mass_kg;
  if (residual != nullptr) *residual = w * (lateral_accel_mps2 - (f.front_n + f.rear_n) * inv_m);
  if (jac != nullptr) {
    for (int j = 0; j < N; ++j) (*jac)(j) = -w * (f.d_front(j) + f.d_rear(j)) * inv_m;
  }
}

// The same, computing the forces at x.
template <typename Scalar, int N>
void saturating_lateral_accel_factor(const SaturatingModel<Scalar>& m,
                                     const Eigen::Matrix<Scalar, N, 1>& x,
                                     Scalar lateral_accel_mps2, Scalar speed_mps,
                                     Scalar steering_rad, Scalar sigma_mps2, Scalar* residual,
                                     Eigen::Matrix<Scalar, 1, N>* jac) {
  saturating_lateral_accel_factor<Scalar, N>(m,
                                             axle_forces<Scalar, N>(m, x, speed_mps, steering_rad),
                                             lateral_accel_mps2, sigma_mps2, residual, jac);
}

template <typename Scalar, int MaxIterations = 8>
using SaturatingOutput = GaussNewtonOutput<Scalar, MaxIterations>;

// The saturating-tyre model policy of the fixed-lag window (fixed_lag_window.hpp, the
// relinearising path): what it keeps per sample, its factors' normal-equation pieces and cost
// at a linearisation point, the warm start, the divergence bound with its linear-tyre fallback,
// and the consistency monitor.
// Ring: the monitor's window, as LinearKalmanFilter's (running fixed-point sums by default).
template <typename ScalarT, bool AdaptStiffness, int MaxIterations,
          typename Ring = RunningConsistencyMonitor<ScalarT, kMonitorCapacity>>
class SaturatingWindowModel {
  static_assert(MaxIterations >= 1 && MaxIterations <= 32, "iteration cap is bounded");

 public:
  using Scalar = ScalarT;
  static constexpr int kN = AdaptStiffness ? 4 : 2;
  static constexpr bool kPaperPrior = false;
  static constexpr bool kRelinearise = true;
  static constexpr bool kLinearMonitorHooks = false;  // its monitor runs in the Gauss-Newton hooks
  static constexpr int kMaxIterations = MaxIterations;
  using Settings = SaturatingConfig<Scalar>;
  using Output = SaturatingOutput<Scalar, MaxIterations>;
  using Mat = Eigen::Matrix<Scalar, kN, kN>;
  using Vec = Eigen::Matrix<Scalar, kN, 1>;
  using Row = Eigen::Matrix<Scalar, 1, kN>;

  // What the window keeps of one gated sample.
  struct Kept {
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

  static ParamCheck validate(const Settings& sc) {
    const ParamCheck c = core::validate(sc, MaxIterations);
    if (!c.ok()) return c;
    const ParamCheck ring = detail::check_ring_capacity<Ring>(sc.monitor);
    if (!ring.ok()) return ring;
    if (AdaptStiffness && !std::is_same_v<Scalar, double>) {
      // Measured: float differs from double by 4.5e-3 rad of beta on a saturating drive
      // (the stiffness scales are weakly observable; tests/core/test_nonlinear_smoother.cpp).
      return {"adapt_stiffness", "needs double: in float beta is off by ~4.5e-3 rad"};
    }
    return {};
  }

  void configure(const EstimatorConfig<Scalar>& cfg, const Settings& sc) {
    sc_ = sc;
    initial_prior_ = cfg.noise.initial_prior;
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
  }

  const ModelConstants<Scalar>& constants() const { return model_; }
  int iterations() const { return sc_.gauss_newton_iterations; }
  bool in_linear_fallback() const { return fallback_left_ > 0; }

  // The initial prior: [beta, r] ~ N(0, initial_prior^2), scales ~ N(1, stiffness_initial^2).
  Scalar initial_information(const EstimatorConfig<Scalar>& /*cfg*/, int state) const {
    if (state >= 2) return Scalar(1) / (sc_.stiffness_initial * sc_.stiffness_initial);
    return Scalar(1) / (initial_prior_ * initial_prior_);
  }
  Vec initial_point() const {
    Vec p = Vec::Zero();
    if constexpr (AdaptStiffness) {
      p(2) = Scalar(1);
      p(3) = Scalar(1);
    }
    return p;
  }

  Kept keep(const GatedSample<Scalar>& gs) const {
    Kept k;
    k.speed_mps = gs.sample.speed_mps;
    k.steering_rad = gs.sample.steering_angle_rad;
    k.lateral_accel_mps2 = gs.sample.lateral_accel_mps2;
    k.yaw_rate_radps = gs.sample.yaw_rate_radps;
    k.use_yaw_rate = gs.use_yaw_rate;
    k.use_lateral_accel = gs.use_lateral_accel;
    return k;
  }

  // Model prediction of the next state from x with sample s (warm start).
  Vec predict(const Vec& x, const Kept& s) const {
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

  // What sample_cost leaves for a linearisation at the same point: the axle forces (the tyre
  // model is the costly part of both).
  using PointCache = AxleForces<Scalar, kN>;

  // forces_at_xb: sample_cost's cache at this xb (the same bits), or nullptr.
  Linearised linearise(const Kept& s, const Vec& xb, const Vec& xn,
                       const PointCache* forces_at_xb = nullptr) const {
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
    const AxleForces<Scalar, kN> f =
        forces_at_xb != nullptr ? *forces_at_xb
                                : axle_forces<Scalar, kN>(tyres(), xb, s.speed_mps, s.steering_rad);
    if (s.use_lateral_accel) {
      Scalar e;
      Row j;
      saturating_lateral_accel_factor<Scalar, kN>(tyres(), f, s.lateral_accel_mps2,
                                                  noise.lateral_accel_mps2, &e, &j);
      l.own.noalias() += j.transpose() * j;
      l.own_g.noalias() -= j.transpose() * e;
    }
    Vec e;
    Mat jp;
    Mat jn;
    saturating_dynamics_factor<Scalar, kN>(tyres(), noise, f, xb, xn, s.speed_mps, &e, &jp, &jn);
    l.own.noalias() += jp.transpose() * jp;
    l.own_g.noalias() -= jp.transpose() * e;
    l.next.noalias() = jn.transpose() * jn;
    l.next_g.noalias() = -(jn.transpose() * e);
    l.cross.noalias() = jn.transpose() * jp;
    return l;
  }

  // Half the squared whitened residuals of sample s's factors at (xb, xn); the forces at xb
  // go to *forces_at_xb when it is given.
  Scalar sample_cost(const Kept& s, const Vec& xb, const Vec& xn,
                     PointCache* forces_at_xb = nullptr) const {
    const SaturatingNoise<Scalar> noise = sample_noise(s);
    Scalar c = Scalar(0);
    if (s.use_yaw_rate) {
      const Scalar e = (s.yaw_rate_radps - xb(1)) / noise.yaw_rate_meas_radps;
      c += e * e;
    }
    const AxleForces<Scalar, kN> f =
        axle_forces<Scalar, kN>(tyres(), xb, s.speed_mps, s.steering_rad);
    if (forces_at_xb != nullptr) *forces_at_xb = f;
    if (s.use_lateral_accel) {
      Scalar e;
      saturating_lateral_accel_factor<Scalar, kN>(tyres(), f, s.lateral_accel_mps2,
                                                  noise.lateral_accel_mps2, &e, nullptr);
      c += e * e;
    }
    Vec e;
    saturating_dynamics_factor<Scalar, kN>(tyres(), noise, f, xb, xn, s.speed_mps, &e, nullptr,
                                           nullptr);
    c += e.squaredNorm();
    return Scalar(0.5) * c;
  }

  // |beta| beyond the bound (with the monitor on): the window has run off; the window
  // restarts on the fallback.
  bool diverged(const Vec& x) const {
    return sc_.monitor.enabled && std::fabs(x(0)) > sc_.monitor.divergence_beta_rad;
  }

  // ---- Step hooks of the window.
  void reset_state() {
    mon_.reset();
    fallback_left_ = 0;
  }
  void begin_step() {
    sigma_inflation_ = Scalar(1);
    sigma_floor_rad_ = Scalar(0);
    model_sigma_rad_ = Scalar(0);
  }
  void on_low_speed() { mon_.reset(); }
  void before_append() {
    if (fallback_left_ > 0) --fallback_left_;
  }
  // After a divergence: this many steps on the linear tyre model.
  void enter_fallback() { fallback_left_ = sc_.monitor.fallback_samples; }

  // NIS of the newest sample's yaw-rate and a_y innovations against the state the previous
  // solve predicted for it (x, p: before this step's iterations): v^T (H P H^T + R)^-1 v.
  // 0 with *dof = 0 when it cannot be formed.
  Scalar innovation_nis(const Kept& st, const Vec& x, const Mat& p, int* dof) const {
    *dof = 0;
    const SaturatingNoise<Scalar> noise = sample_noise(st);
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
    return core::innovation_nis(v, h, r, m, p, dof);
  }

  // The consistency monitor after a successful step: windowed NIS (the newest innovation and,
  // when the window holds a transition, prev -> newest's whitened dynamics residuals after the
  // fit) and the plausibility gate on the lag-0 estimate. Sets kStatusModelMismatch and the
  // sigma inflation the readout applies.
  void monitor(const GatedSample<Scalar>& gs, Scalar nis_sample, int nis_dof, const Vec& x_newest,
               const Kept* prev, const Vec* x_prev, Output* out) {
    const SaturatingMonitorConfig<Scalar>& mc = sc_.monitor;
    if (!mc.enabled) return;
    MonitorInput<Scalar> in = monitor_input(gs, x_newest(0), x_newest(1),
                                            std::isfinite(nis_sample) ? nis_sample : Scalar(0),
                                            nis_dof, sat_.lateral_accel_gain);
    if (prev != nullptr) {
      // The yaw-moment and slip balance that the measurements alone cannot check (post-fit,
      // so conservative).
      Vec e;
      saturating_dynamics_factor<Scalar, kN>(tyres(), sample_noise(*prev), *x_prev, x_newest,
                                             prev->speed_mps, prev->steering_rad, &e, nullptr,
                                             nullptr);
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
    model_sigma_rad_ = v.model_sigma_rad;
    out->sigma_inflation = v.sigma_inflation;
    out->sigma_floor_rad = v.sigma_floor_rad;
    out->model_sigma_rad = v.model_sigma_rad;
  }

  // sigma_beta of a window state: inflated by the monitor's verdict of the last step (1 and 0
  // when consistent).
  Scalar readout_sigma(Scalar beta_variance) const {
    return monitored_sigma(std::sqrt(beta_variance), sigma_inflation_, sigma_floor_rad_,
                           model_sigma_rad_);
  }

 private:
  // The tyre model in use: the saturating one, or the linear one after a divergence.
  const SaturatingModel<Scalar>& tyres() const { return fallback_left_ > 0 ? sat_linear_ : sat_; }

  // The sigmas of sample s's factors (force_error_fraction above).
  SaturatingNoise<Scalar> sample_noise(const Kept& s) const {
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

  SaturatingConfig<Scalar> sc_{};
  Scalar initial_prior_{1};
  ModelConstants<Scalar> model_{};
  SaturatingModel<Scalar> sat_{};
  SaturatingModel<Scalar> sat_linear_{};
  SaturatingNoise<Scalar> noise_{};
  Ring mon_{};
  int fallback_left_{0};
  Scalar sigma_inflation_{1};
  Scalar sigma_floor_rad_{0};
  Scalar model_sigma_rad_{0};
};

// The saturating smoother: the fixed-lag window on the saturating model. WindowLength is the
// capacity; configure(cfg, settings, M) picks the window length 1 .. WindowLength.
template <typename Scalar, std::size_t WindowLength = 5, bool AdaptStiffness = false,
          int MaxIterations = 8>
using SaturatingFixedLagSmoother =
    FixedLagWindow<SaturatingWindowModel<Scalar, AdaptStiffness, MaxIterations>, WindowLength>;

}  // namespace sideslip::core
