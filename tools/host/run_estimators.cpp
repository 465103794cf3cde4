#include "host/run_estimators.hpp"

#include <cmath>
#include <type_traits>

#include <fmt/format.h>

#include "host/run_estimators_detail.hpp"

namespace sideslip::host {

namespace {

template <typename Scalar>
std::vector<core::Sample<Scalar>> convert(const std::vector<core::Sample<double>>& in) {
  std::vector<core::Sample<Scalar>> out(in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    out[k].speed_mps = static_cast<Scalar>(in[k].speed_mps);
    out[k].steering_angle_rad = static_cast<Scalar>(in[k].steering_angle_rad);
    out[k].lateral_accel_mps2 = static_cast<Scalar>(in[k].lateral_accel_mps2);
    out[k].yaw_rate_radps = static_cast<Scalar>(in[k].yaw_rate_radps);
  }
  return out;
}

// The fixed-lag families run in their own translation units (run_fixed_lag.cpp,
// run_saturating.cpp, run_adaptive.cpp); the Kalman filter and the batch run here.
template <typename Scalar>
std::vector<EstimateRow> run_typed(const VehicleFile& vehicle,
                                   const std::vector<core::Sample<double>>& samples_d,
                                   const RunOptions& opt) {
  using detail::row_of;
  using detail::throw_config;
  core::EstimatorConfig<Scalar> cfg = estimator_config_as<Scalar>(vehicle.estimator);
  cfg.prior_mode = opt.prior_mode;
  const std::vector<core::Sample<Scalar>> samples = convert<Scalar>(samples_d);
  std::vector<EstimateRow> rows(samples.size());
  switch (opt.kind) {
    case EstimatorKind::kFixedLag:
      if (opt.ay_offset || opt.offset_walk_mps2) {
        core::OffsetNoise<Scalar> on;
        on.offset_walk_mps2 =
            static_cast<Scalar>(opt.offset_walk_mps2.value_or(vehicle.ay_offset.offset_walk_mps2));
        on.offset_initial_mps2 = static_cast<Scalar>(vehicle.ay_offset.offset_initial_mps2);
        detail::run_offset<Scalar>(cfg, on, samples, opt, &rows);
      } else {
        detail::run_fixed_lag<Scalar>(cfg, samples, opt, &rows);
      }
      break;
    case EstimatorKind::kSaturating:
      if (!opt.saturating.adapt_stiffness) {
        detail::run_saturating<Scalar, false>(vehicle, cfg, samples, opt, &rows);
      } else if constexpr (std::is_same_v<Scalar, double>) {
        detail::run_saturating<double, true>(vehicle, cfg, samples, opt, &rows);
      } else {
        // core refuses it too (SaturatingFixedLagSmoother::configure); not instantiated.
        throw InputError(
            "option --float: the adaptive smoother (--estimator adaptive, --adaptive) needs "
            "double; in float its beta is off by ~4.5e-3 rad");
      }
      break;
    case EstimatorKind::kBlend:
      detail::run_blend<Scalar>(vehicle, cfg, samples, opt, &rows);
      break;
    case EstimatorKind::kKalman: {
      core::LinearKalmanFilter<Scalar> kf;
      core::KalmanConfig<Scalar> kc = kalman_config_as<Scalar>(vehicle.kalman);
      kc.monitor.enabled = kc.monitor.enabled && opt.consistency_monitor;
      detail::apply_monitor_options(opt, &kc.monitor);
      if (kf.configure(cfg, kc) != core::kStatusOk) {
        throw_config(kf.check());
      }
      for (std::size_t n = 0; n < samples.size(); ++n) {
        const core::KalmanOutput<Scalar> out = kf.step(samples[n]);
        rows[n] = row_of(out.estimate, out.status);
      }
      break;
    }
    case EstimatorKind::kBatch: {
      core::BatchSmoother<Scalar> batch;
      if (batch.configure(cfg) != core::kStatusOk) throw_config(batch.check());
      std::vector<core::BatchCell<Scalar>> cells(samples.size());
      std::vector<core::Estimate<Scalar>> est(samples.size());
      std::vector<core::Status> status(samples.size());
      batch.solve(samples.data(), samples.size(), cells.data(), cells.size(), est.data(),
                  status.data());
      // Its consistency monitor, with the shared defaults (fgls's friction gate).
      std::size_t next = 0;
      core::ConsistencyMonitorConfig<Scalar> mc{};
      detail::apply_monitor_options(opt, &mc);
      if (batch.monitor([&]() { return samples[next++]; }, samples.size(), mc, est.data(),
                        status.data()) != core::kStatusOk) {
        throw_config(core::validate(mc));
      }
      for (std::size_t n = 0; n < samples.size(); ++n) rows[n] = row_of(est[n], status[n]);
      break;
    }
  }
  return rows;
}

}  // namespace

void check_run_options(const RunOptions& opt) {
  if ((opt.ay_offset || opt.offset_walk_mps2) && opt.kind != EstimatorKind::kFixedLag) {
    throw InputError("options --ay-offset / --ay-offset-walk: only with --estimator fgls");
  }
  const bool has_monitor_switch =
      opt.kind == EstimatorKind::kFixedLag || opt.kind == EstimatorKind::kKalman;
  if ((opt.model_sigma_base_rad || opt.model_sigma_rear_slip_fraction) &&
      !opt.consistency_monitor) {
    throw InputError(
        "options --model-sigma-base / --model-sigma-rear-slip-fraction: the band is the "
        "consistency monitor's, and --no-monitor turns it off");
  }
  if ((opt.mismatch_sigma_floor_rad || opt.mismatch_sigma_fraction) && !opt.consistency_monitor) {
    throw InputError(
        "options --mismatch-sigma-floor / --mismatch-sigma-fraction: the floor is the "
        "consistency monitor's, and --no-monitor turns it off");
  }
  if (opt.road_mu && !opt.consistency_monitor) {
    throw InputError(
        "option --road-mu: arms the consistency monitor's friction gate, which --no-monitor does "
        "not run");
  }
  if (opt.road_mu && opt.kind == EstimatorKind::kBlend) {
    throw InputError(
        "option --road-mu: not with --estimator blend (its own friction gate takes --tyre-mu)");
  }
  if (opt.road_mu &&
      !(std::isfinite(*opt.road_mu) && *opt.road_mu >= 0.05 && *opt.road_mu <= 3.0)) {
    throw InputError(fmt::format("option --road-mu: {} is outside [0.05, 3]", *opt.road_mu));
  }
  if (!opt.consistency_monitor && !has_monitor_switch) {
    throw InputError(
        "option --no-monitor: only with --estimator fgls (--ay-offset included) or kf (the "
        "saturating smoother's monitor is in its settings; batch runs it after the solve)");
  }
  // The vehicle file's [ay_offset] range: 1e7 ran (the core's own bound is 1e8), and a NaN was
  // a "configuration: 'offset_walk_mps2'" error that did not name the option.
  if (opt.offset_walk_mps2 && !(std::isfinite(*opt.offset_walk_mps2) &&
                                *opt.offset_walk_mps2 >= 1e-9 && *opt.offset_walk_mps2 <= 10.0)) {
    throw InputError(
        fmt::format("option --ay-offset-walk: {} is outside [1e-9, 10] m/s^2 (as [ay_offset] "
                    "offset_walk_mps2)",
                    *opt.offset_walk_mps2));
  }
  if (opt.kind == EstimatorKind::kFixedLag) {
    if (opt.window < 1 || opt.window > kMaxWindow) {
      throw InputError(fmt::format("option --window: {} is outside 1..{}", opt.window, kMaxWindow));
    }
    if (opt.lag && *opt.lag >= opt.window) {
      throw InputError(
          fmt::format("option --lag: {} must be below the window length {}", *opt.lag, opt.window));
    }
  }
  check_blend_options_only_with_blend(
      opt.blend_linear_weight || opt.blend_friction_margin || opt.blend_sigma_power,
      opt.kind == EstimatorKind::kBlend);
  if (opt.kind == EstimatorKind::kBlend && opt.lag && *opt.lag != 0) {
    throw InputError(fmt::format(
        "option --lag: {}: the blend reports lag 0 only (its Kalman filter is causal)", *opt.lag));
  }
  if (opt.kind == EstimatorKind::kSaturating || opt.kind == EstimatorKind::kBlend) {
    if (opt.window < 1 || opt.window > kMaxSaturatingWindow) {
      throw InputError(
          fmt::format("option --window: {} is outside 1..{} for the saturating smoother",
                      opt.window, kMaxSaturatingWindow));
    }
    if (opt.lag && *opt.lag >= opt.window) {
      throw InputError(
          fmt::format("option --lag: {} must be below the window length {}", *opt.lag, opt.window));
    }
  }
}

void check_blend_options_only_with_blend(bool any_blend_option, bool blend) {
  if (any_blend_option && !blend) {
    throw InputError(
        "options --blend-linear-weight / --blend-sigma-power / --blend-friction-margin: only "
        "with --estimator blend");
  }
}

std::vector<EstimateRow> run_estimator(const VehicleFile& vehicle,
                                       const std::vector<core::Sample<double>>& samples,
                                       const RunOptions& opt) {
  check_run_options(opt);
  const RunOptions o = with_file_settings(vehicle, opt);
  return o.use_float ? run_typed<float>(vehicle, samples, o)
                     : run_typed<double>(vehicle, samples, o);
}

RunOptions with_file_settings(const VehicleFile& vehicle, const RunOptions& opt) {
  RunOptions o = opt;
  const bool monitored = o.consistency_monitor;
  if (vehicle.has_model_band && monitored) {
    if (!o.model_sigma_base_rad) o.model_sigma_base_rad = vehicle.model_band.base_rad;
    if (!o.model_sigma_rear_slip_fraction) {
      o.model_sigma_rear_slip_fraction = vehicle.model_band.rear_slip_fraction;
    }
  }
  // The file's road friction arms the friction gate where the option could (not the blend,
  // whose own gate takes the tyre mu, nor an estimator without the monitor).
  if (vehicle.road_mu && !o.road_mu && monitored && o.kind != EstimatorKind::kBlend) {
    o.road_mu = vehicle.road_mu;
  }
  if (vehicle.has_blend && o.kind == EstimatorKind::kBlend) {
    if (!o.blend_linear_weight) o.blend_linear_weight = vehicle.blend_linear_weight;
    if (!o.blend_sigma_power) o.blend_sigma_power = vehicle.blend_sigma_power;
  }
  return o;
}

namespace {
std::string describe_estimator(const RunOptions& o) {
  switch (o.kind) {
    case EstimatorKind::kKalman:
      return o.consistency_monitor ? "kf" : "kf no-monitor";
    case EstimatorKind::kBatch:
      return "batch";
    case EstimatorKind::kBlend:
      return fmt::format(
          "blend(w={:g}, p={}, k={:g}, kf + nonlinear(mu={}) M={}) lag=0",
          o.blend_linear_weight.value_or(core::BlendConfig<double>{}.linear_weight),
          o.blend_sigma_power.value_or(core::BlendConfig<double>{}.sigma_power),
          o.blend_friction_margin.value_or(core::BlendConfig<double>{}.friction_margin),
          o.saturating.tyre_mu ? fmt::format("{:g}", *o.saturating.tyre_mu) : std::string("tyre"),
          o.window);
    case EstimatorKind::kSaturating:
      return fmt::format(
          "{}(mu={}) M={} lag={}",
          o.saturating.adapt_stiffness
              ? fmt::format("adaptive(sw={:g})", o.saturating.stiffness_walk)
              : std::string("nonlinear"),
          o.saturating.tyre_mu ? fmt::format("{:g}", *o.saturating.tyre_mu) : std::string("tyre"),
          o.window, o.lag.value_or(o.window - 1));
    case EstimatorKind::kFixedLag:
      break;
  }
  const char* no_monitor = o.consistency_monitor ? "" : " no-monitor";
  if (o.offset_walk_mps2) {
    return fmt::format("fgls-offset(sb={:g}) M={} lag={}{}", *o.offset_walk_mps2, o.window,
                       o.lag.value_or(o.window - 1), no_monitor);
  }
  if (o.ay_offset) {
    return fmt::format("fgls-offset M={} lag={}{}", o.window, o.lag.value_or(o.window - 1),
                       no_monitor);
  }
  return fmt::format("fgls-{} M={} lag={}{}",
                     o.prior_mode == core::PriorMode::kPaper ? "paper" : "marginal", o.window,
                     o.lag.value_or(o.window - 1), o.consistency_monitor ? "" : " no-monitor");
}
}  // namespace

// The run's name in summaries and JSON; an armed friction gate is named with its mu.
std::string describe(const RunOptions& o) {
  const std::string d = describe_estimator(o);
  return o.road_mu ? fmt::format("{} road-mu={:g}", d, *o.road_mu) : d;
}

}  // namespace sideslip::host
