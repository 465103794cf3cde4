// Linear Kalman filter baseline on the same discrete single-track model, as
// the paper's comparison: state [beta, r], prediction at u_{k-1}, delta_{k-1},
// measurements [a_y, r] at u_k, delta_k. It carries the consistency monitor
// (consistency_monitor.hpp): the NIS of its innovations and the kinematic gates; a mismatch
// sets kStatusModelMismatch (not usable) and widens sigma_beta. The state is never changed
// by the monitor.
#pragma once

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/input_gate.hpp"

namespace sideslip::core {

enum class ProcessNoiseModel : unsigned char {
  kSteering,  // Q = G G^T sigma_delta^2 (the authors': steering noise through the input)
  kDiagonal,  // Q = diag(sigma_beta^2, sigma_r^2) (equals the factor graph's dynamics)
};

template <typename Scalar>
struct KalmanConfig {
  ProcessNoiseModel process_noise{ProcessNoiseModel::kSteering};
  Scalar steering_noise_rad{Scalar(2.3)};        // sigma_delta for kSteering
  Scalar beta_process_rad{Scalar(4e-3)};         // for kDiagonal
  Scalar yaw_rate_process_radps{Scalar(9e-3)};   // for kDiagonal
  Scalar lateral_accel_meas_mps2{Scalar(0.98)};  // R
  Scalar yaw_rate_meas_radps{Scalar(0.0044)};    // R
  Scalar initial_sigma{Scalar(100)};             // P0 = initial_sigma^2 I, x0 = 0
  // The rules and values of the saturating smoother's monitor (chosen on the zoo's training
  // seeds: docs/consistency-monitor.md) but the friction gate's, its own; enabled = false gives
  // the plain filter.
  ConsistencyMonitorConfig<Scalar> monitor{kalman_monitor_defaults<Scalar>()};
};

template <typename Scalar>
ParamCheck validate(const KalmanConfig<Scalar>& k) {
  using detail::sigma_ok;
  if (!sigma_ok(k.steering_noise_rad)) return {"steering_noise_rad", "must be in [1e-9, 1e8)"};
  if (!sigma_ok(k.beta_process_rad)) return {"beta_process_rad", "must be in [1e-9, 1e8)"};
  if (!sigma_ok(k.yaw_rate_process_radps)) {
    return {"yaw_rate_process_radps", "must be in [1e-9, 1e8)"};
  }
  if (!sigma_ok(k.lateral_accel_meas_mps2)) {
    return {"lateral_accel_meas_mps2", "must be in [1e-9, 1e8)"};
  }
  if (!sigma_ok(k.yaw_rate_meas_radps)) return {"yaw_rate_meas_radps", "must be in [1e-9, 1e8)"};
  if (!sigma_ok(k.initial_sigma)) return {"initial_sigma", "must be in [1e-9, 1e8)"};
  return validate(k.monitor);
}

template <typename Scalar>
struct KalmanOutput {
  Status status{kStatusNoEstimate};
  Estimate<Scalar> estimate{};  // sigma_beta_rad after the monitor's verdict
  MonitorVerdict<Scalar> monitor{};
};

// Ring: the monitor's window. By default the running fixed-point sums (O(1) a step, the worst
// step too: re-summing a full window of the default 100 cells cost ~2,500 instructions a step
// on the M4F, scripts/step-cost: worst step 3,207 -> 725);
// ConsistencyMonitor<Scalar> re-sums in Scalar (a test checks the two agree but for the sums'
// quantisation).
template <typename Scalar, typename Ring = RunningConsistencyMonitor<Scalar, kMonitorCapacity>>
class LinearKalmanFilter {
 public:
  Status configure(const EstimatorConfig<Scalar>& cfg, const KalmanConfig<Scalar>& kcfg) {
    check_ = validate(cfg);
    if (check_.ok()) check_ = validate(kcfg);
    if (check_.ok()) check_ = detail::check_ring_capacity<Ring>(kcfg.monitor);
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    kcfg_ = kcfg;
    model_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    reset();
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }

  void reset() {
    gate_.reset();
    monitor_.reset();
    restart();
  }

  KalmanOutput<Scalar> step(const Sample<Scalar>& in) {
    KalmanOutput<Scalar> out;
    const GatedSample<Scalar> gs = gate_.open_step(configured_, cfg_.limits, in);
    out.status = gs.status;
    if (!configured_) return out;
    if (!gs.fuse) {
      restart();
      monitor_.reset();
      out.estimate = low_speed_estimate(model_, gs);
      return out;
    }
    if (have_prev_) predict();
    nis_ = Scalar(0);
    nis_dof_ = 0;
    if (!update(gs)) {
      out.status |= kStatusNotPositiveDefinite | kStatusRestarted;
      restart();
      if (!update(gs)) {
        restart();
        out.status |= kStatusNoEstimate;
        return out;
      }
    }
    prev_speed_mps_ = gs.sample.speed_mps;
    prev_steering_rad_ = gs.sample.steering_angle_rad;
    have_prev_ = true;
    out.estimate.state.beta_rad = x_(0);
    out.estimate.state.yaw_rate_radps = x_(1);
    out.estimate.beta_sigma_rad = std::sqrt(p_(0, 0));
    if (kcfg_.monitor.enabled) {
      // nis_: of this step's innovations against the prediction (0 after a restart).
      const MonitorInput<Scalar> m = monitor_input(gs, x_(0), x_(1), nis_, nis_dof_);
      out.monitor =
          monitor_.step(kcfg_.monitor, m, cfg_.sample_period_s, cfg_.vehicle.cog_to_rear_axle_m);
      if (out.monitor.mismatch) out.status |= kStatusModelMismatch;
      out.estimate.beta_sigma_rad = monitored_sigma(out.estimate.beta_sigma_rad, out.monitor);
    }
    return out;
  }

 private:
  void restart() {
    const Scalar v = kcfg_.initial_sigma * kcfg_.initial_sigma;
    x_ = zero_vec2<Scalar>();
    p_ = diag2(v, v);
    have_prev_ = false;
    nis_ = Scalar(0);
    nis_dof_ = 0;
  }

  void predict() {
    const Transition<Scalar> t = discrete_transition(model_, prev_speed_mps_);
    x_ = predict_state(t, x_, prev_steering_rad_);
    // P = F P F^T + Q
    const Mat2<Scalar> fp = mul(t.f, p_);
    Mat2<Scalar> fpft;
    fpft(0, 0) = fp(0, 0) * t.f(0, 0) + fp(0, 1) * t.f(0, 1);
    fpft(1, 0) = fp(1, 0) * t.f(0, 0) + fp(1, 1) * t.f(0, 1);
    fpft(1, 1) = fp(1, 0) * t.f(1, 0) + fp(1, 1) * t.f(1, 1);
    Mat2<Scalar> q;
    if (kcfg_.process_noise == ProcessNoiseModel::kSteering) {
      const Scalar s2 = kcfg_.steering_noise_rad * kcfg_.steering_noise_rad;
      q(0, 0) = t.g(0) * t.g(0) * s2;
      q(1, 0) = t.g(1) * t.g(0) * s2;
      q(1, 1) = t.g(1) * t.g(1) * s2;
    } else {
      q(0, 0) = kcfg_.beta_process_rad * kcfg_.beta_process_rad;
      q(1, 0) = Scalar(0);
      q(1, 1) = kcfg_.yaw_rate_process_radps * kcfg_.yaw_rate_process_radps;
    }
    p_(0, 0) = fpft(0, 0) + q(0, 0);
    p_(1, 0) = fpft(1, 0) + q(1, 0);
    p_(0, 1) = p_(1, 0);
    p_(1, 1) = fpft(1, 1) + q(1, 1);
  }

  // Sequential scalar updates (a_y then r): identical to the joint update for
  // a diagonal R, and needs no 2x2 inverse.
  bool update(const GatedSample<Scalar>& gs) {
    const Sample<Scalar>& s = gs.sample;
    if (gs.use_lateral_accel) {
      const RowVec2<Scalar> h = lateral_accel_row(model_, s.speed_mps);
      const Scalar z =
          s.lateral_accel_mps2 - model_.front_stiffness_over_mass * s.steering_angle_rad;
      const Scalar r = kcfg_.lateral_accel_meas_mps2 * kcfg_.lateral_accel_meas_mps2;
      if (!scalar_update(h(0), h(1), z, r)) return false;
    }
    if (gs.use_yaw_rate) {
      const Scalar r = kcfg_.yaw_rate_meas_radps * kcfg_.yaw_rate_meas_radps;
      if (!scalar_update(Scalar(0), Scalar(1), s.yaw_rate_radps, r)) return false;
    }
    return all_finite(x_);
  }

  // Joseph-form update with measurement row [h0 h1], keeps P symmetric PSD.
  bool scalar_update(Scalar h0, Scalar h1, Scalar z, Scalar r) {
    const Scalar ph0 = p_(0, 0) * h0 + p_(0, 1) * h1;
    const Scalar ph1 = p_(1, 0) * h0 + p_(1, 1) * h1;
    const Scalar s = h0 * ph0 + h1 * ph1 + r;
    if (!(s > Scalar(0)) || !std::isfinite(s)) return false;
    const Scalar k0 = ph0 / s;
    const Scalar k1 = ph1 / s;
    const Scalar innov = z - (h0 * x_(0) + h1 * x_(1));
    // Sequential scalar innovations are independent: their v^2 / s sum to the joint NIS.
    if (have_prev_) {
      nis_ += innov * innov / s;
      ++nis_dof_;
    }
    x_(0) = x_(0) + k0 * innov;
    x_(1) = x_(1) + k1 * innov;
    // P = (I - K H) P (I - K H)^T + K r K^T
    const Scalar a00 = Scalar(1) - k0 * h0;
    const Scalar a01 = -k0 * h1;
    const Scalar a10 = -k1 * h0;
    const Scalar a11 = Scalar(1) - k1 * h1;
    Mat2<Scalar> a;
    a(0, 0) = a00;
    a(0, 1) = a01;
    a(1, 0) = a10;
    a(1, 1) = a11;
    const Mat2<Scalar> ap = mul(a, p_);
    Mat2<Scalar> np;
    np(0, 0) = ap(0, 0) * a00 + ap(0, 1) * a01 + k0 * r * k0;
    np(1, 0) = ap(1, 0) * a00 + ap(1, 1) * a01 + k1 * r * k0;
    np(1, 1) = ap(1, 0) * a10 + ap(1, 1) * a11 + k1 * r * k1;
    np(0, 1) = np(1, 0);
    if (!(np(0, 0) > Scalar(0)) || !(np(1, 1) > Scalar(0))) return false;
    p_ = np;
    return true;
  }

  EstimatorConfig<Scalar> cfg_{};
  KalmanConfig<Scalar> kcfg_{};
  ModelConstants<Scalar> model_{};
  ParamCheck check_{};
  InputGate<Scalar> gate_{};
  Vec2<Scalar> x_{};
  Mat2<Scalar> p_{};
  Scalar prev_speed_mps_{0};
  Scalar prev_steering_rad_{0};
  Ring monitor_{};
  Scalar nis_{0};  // this step's NIS so far (innovations against a prediction only)
  int nis_dof_{0};
  bool have_prev_{false};
  bool configured_{false};
};

}  // namespace sideslip::core
