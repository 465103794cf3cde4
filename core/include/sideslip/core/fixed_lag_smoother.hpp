// The paper's fixed-lag factor-graph smoother (§3) on x_k = [beta_k, r_k]: the model policy of
// the one fixed-lag window (fixed_lag_window.hpp) with the factors of bicycle_model.hpp
// (residuals 7a-7d), whose normal-equation terms normal_equations.hpp builds. Both of the
// paper's window priors: PriorMode::kPaper (the authors' sigma-100 prior on the window's first
// state) and kMarginal (the oldest state marginalised: lag 0 equals the batch solution).
// It carries the consistency monitor (consistency_monitor.hpp) with the Kalman filter's rules and
// values (ConsistencyMonitorConfig's defaults): the NIS of the newest sample's yaw-rate and a_y
// innovations against the previous solve's prediction, and the kinematic gates on lag 0. A
// mismatch sets kStatusModelMismatch and widens sigma_beta; beta is never touched.
#pragma once

#include <cstddef>

#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/fixed_lag_window.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

// The linear smoother's monitor ring: its NIS window is at most this many samples. The
// default window (100) fits; a 400-sample ring (the Kalman filter's capacity) would be 9.6 KB
// in float, too much for the M4F image's RAM budget.
constexpr int kLinearMonitorCapacity = 100;

namespace detail {
// The monitor's state and the window hooks every monitored linear model shares (a base of the
// model, so that it takes no byte without the monitor): fixed_lag_smoother.hpp's [beta, r] and
// offset_smoother.hpp's [beta, r, b].
template <typename Scalar, bool Monitored, typename Ring>
struct LinearMonitorState {
  ConsistencyMonitorConfig<Scalar> config{};
  Scalar dt_s{0};
  Scalar lr_m{0};
  Ring ring{};
  Scalar sigma_inflation{1};
  Scalar sigma_floor_rad{0};
  Scalar model_sigma_rad{0};  // the monitor's model band (0 before a verdict)

  void configure_monitor(const EstimatorConfig<Scalar>& cfg,
                         const ConsistencyMonitorConfig<Scalar>& mc) {
    config = mc;
    dt_s = cfg.sample_period_s;
    lr_m = cfg.vehicle.cog_to_rear_axle_m;
  }
  void reset_monitor() { ring.reset(); }
  void begin_step() {
    sigma_inflation = Scalar(1);
    sigma_floor_rad = Scalar(0);
    model_sigma_rad = Scalar(0);
  }
  // The verdict on a successful step from the monitor's input: sets kStatusModelMismatch and
  // the sigma inflation, floor and band the readout applies.
  void judge(const MonitorInput<Scalar>& in, Status* status) {
    const MonitorVerdict<Scalar> v = ring.step(config, in, dt_s, lr_m);
    if (v.mismatch) *status |= kStatusModelMismatch;
    sigma_inflation = v.sigma_inflation;
    sigma_floor_rad = v.sigma_floor_rad;
    model_sigma_rad = v.model_sigma_rad;
  }
  // Every lag read out after a step gets that step's verdict and model band (of the lag-0
  // estimate's rear slip angle), as the inflation always did: the ECU transmits lag 0, where
  // it is the sample's own; at a lag L > 0 it is the band of the sample L steps newer.
  Scalar readout_sigma(Scalar sigma) const {
    if (!config.enabled) return sigma;
    return monitored_sigma(sigma, sigma_inflation, sigma_floor_rad, model_sigma_rad);
  }
};
// Without the monitor: no state; the hooks exist for the model's using-declarations only (the
// window never calls them then).
template <typename Scalar, typename Ring>
struct LinearMonitorState<Scalar, false, Ring> {
  void reset_monitor() {}
  void begin_step() {}
  Scalar readout_sigma(Scalar sigma) const { return sigma; }
};

// The model's settings: the monitor's, or none.
template <typename Scalar, bool Monitored>
struct LinearWindowSettings {
  ConsistencyMonitorConfig<Scalar> monitor{};  // enabled = false: the paper's plain smoother
};
template <typename Scalar>
struct LinearWindowSettings<Scalar, false> {};
}  // namespace detail

// Monitored = false drops the monitor's state and hooks. Ring: the monitor's window, by default
// the running fixed-point sums (O(1) a step, the ECU's budget; the Kalman filter's default ring
// too); the re-summing ConsistencyMonitor<Scalar, kLinearMonitorCapacity> sums in Scalar (a test
// compares the two estimators' verdicts with both rings).
template <typename ScalarT, bool Monitored = true,
          typename Ring = RunningConsistencyMonitor<ScalarT, kLinearMonitorCapacity>>
struct BicycleWindowModel : private detail::LinearMonitorState<ScalarT, Monitored, Ring> {
 private:
  using MonitorBase = detail::LinearMonitorState<ScalarT, Monitored, Ring>;

 public:
  using Scalar = ScalarT;
  static constexpr int kN = 2;
  static constexpr bool kPaperPrior = true;
  using Settings = detail::LinearWindowSettings<Scalar, Monitored>;
  static constexpr bool kRelinearise = false;  // linear: terms built once, kept
  static constexpr bool kLinearMonitorHooks = Monitored;
  using Kept = WindowTerms<Scalar, kN>;
  using Output = SmootherOutput<Scalar>;

  static ParamCheck validate(const Settings& settings) {
    if constexpr (Monitored) {
      const int n = settings.monitor.nis_window_samples;
      if (n < 1 || n > kLinearMonitorCapacity) {
        return {"nis_window_samples", "must be in 1..100 for the linear smoother"};
      }
      return core::validate(settings.monitor);
    } else {
      (void)settings;
      return {};
    }
  }

  void configure(const EstimatorConfig<Scalar>& cfg, const Settings& settings) {
    constants_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    if constexpr (Monitored) {
      this->configure_monitor(cfg, settings.monitor);
    } else {
      (void)settings;
    }
  }

  const ModelConstants<Scalar>& constants() const { return constants_; }

  WindowTerms<Scalar, 2> terms(const EstimatorConfig<Scalar>& cfg,
                               const GatedSample<Scalar>& gs) const {
    const SampleTerms<Scalar> t = sample_terms(constants_, cfg.noise, gs);
    WindowTerms<Scalar, 2> w;
    w.own[0] = t.meas_info(0, 0) + t.dyn_info_prev(0, 0);
    w.own[1] = t.meas_info(1, 0) + t.dyn_info_prev(1, 0);
    w.own[2] = t.meas_info(1, 1) + t.dyn_info_prev(1, 1);
    w.own_rhs[0] = t.meas_rhs(0) + t.dyn_rhs_prev(0);
    w.own_rhs[1] = t.meas_rhs(1) + t.dyn_rhs_prev(1);
    w.cross[0][0] = t.dyn_cross(0, 0);
    w.cross[0][1] = t.dyn_cross(0, 1);
    w.cross[1][0] = t.dyn_cross(1, 0);
    w.cross[1][1] = t.dyn_cross(1, 1);
    w.next_rhs[0] = t.dyn_rhs_next(0);
    w.next_rhs[1] = t.dyn_rhs_next(1);
    return w;
  }

  Mat2<Scalar> dynamics_info_next(const EstimatorConfig<Scalar>& cfg) const {
    return core::dynamics_info_next(cfg.noise);
  }

  Scalar initial_information(const EstimatorConfig<Scalar>& cfg, int /*state*/) const {
    return Scalar(1) / (cfg.noise.initial_prior * cfg.noise.initial_prior);
  }

  // ---- Monitor hooks of the window.
  // (Called by the window only when Monitored.)
  using MonitorBase::begin_step;
  using MonitorBase::readout_sigma;
  using MonitorBase::reset_monitor;

  // NIS of the sample's yaw-rate and a_y innovations against the predicted state x with
  // covariance p: e^T (J p J^T + I)^-1 e with the whitened residuals e and Jacobians J of
  // bicycle_model.hpp (residuals 7c, 7d) at x. 0 with *dof = 0 when it cannot be formed.
  Scalar innovation_nis(const EstimatorConfig<Scalar>& cfg, const GatedSample<Scalar>& gs,
                        const Vec2<Scalar>& x, const Mat2<Scalar>& p, int* dof) const {
    *dof = 0;
    if constexpr (!Monitored) {
      (void)cfg, (void)gs, (void)x, (void)p;
      return Scalar(0);
    } else {
      if (!this->config.enabled) return Scalar(0);
    }
    Scalar e[2] = {Scalar(0), Scalar(0)};
    RowVec2<Scalar> j[2] = {RowVec2<Scalar>::Zero(), RowVec2<Scalar>::Zero()};
    int m = 0;
    if (gs.use_yaw_rate) {
      yaw_rate_factor(x, gs.sample.yaw_rate_radps, cfg.noise.yaw_rate_meas_radps, &e[m], &j[m]);
      ++m;
    }
    if (gs.use_lateral_accel) {
      lateral_accel_factor(constants_, x, gs.sample.lateral_accel_mps2, gs.sample.speed_mps,
                           gs.sample.steering_angle_rad, cfg.noise.lateral_accel_mps2, &e[m],
                           &j[m]);
      ++m;
    }
    const Scalar unit[2] = {Scalar(1), Scalar(1)};  // whitened: R = I
    return core::innovation_nis(e, j, unit, m, p, dof);
  }

  // The verdict on a successful step: sets kStatusModelMismatch and the sigma inflation the
  // readout applies.
  void monitor(const GatedSample<Scalar>& gs, Scalar nis, int dof, const Vec2<Scalar>& x_newest,
               Output* out) {
    if constexpr (Monitored) {
      if (!this->config.enabled) return;
      this->judge(monitor_input(gs, x_newest(0), x_newest(1), nis, dof), &out->status);
    } else {
      (void)gs, (void)nis, (void)dof, (void)x_newest, (void)out;
    }
  }

 private:
  ModelConstants<Scalar> constants_{};
};

// Window of WindowLength samples (the capacity; configure() may choose a shorter one), with
// the consistency monitor.
template <typename Scalar, std::size_t WindowLength = 5>
using FixedLagSmoother = FixedLagWindow<BicycleWindowModel<Scalar>, WindowLength>;

// The same smoother without the monitor's ring: the same beta, r and (unmonitored) sigma_beta
// bit for bit.
template <typename Scalar, std::size_t WindowLength = 5>
using FixedLagSmootherWithoutMonitor =
    FixedLagWindow<BicycleWindowModel<Scalar, /*Monitored=*/false>, WindowLength>;

}  // namespace sideslip::core
