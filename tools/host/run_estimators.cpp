#include "host/run_estimators.hpp"

#include <algorithm>
#include <memory>
#include <type_traits>
#include <utility>

#include <fmt/format.h>

#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "sideslip/core/sideslip.hpp"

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

template <typename Scalar>
EstimateRow row_of(const core::Estimate<Scalar>& e, core::Status status) {
  EstimateRow r;
  r.beta_rad = static_cast<double>(e.state.beta_rad);
  r.yaw_rate_radps = static_cast<double>(e.state.yaw_rate_radps);
  r.beta_sigma_rad = static_cast<double>(e.beta_sigma_rad);
  r.status = status;
  return r;
}

void throw_config(const core::ParamCheck& c) {
  throw InputError(fmt::format("configuration: '{}' {}", c.bad_field ? c.bad_field : "?",
                               c.reason ? c.reason : "is invalid"));
}

// The estimate part of each smoother's readout (one field name per type).
template <typename Scalar>
const core::Estimate<Scalar>& estimate_of(const core::Estimate<Scalar>& e) {
  return e;
}
template <typename Scalar>
const core::Estimate<Scalar>& estimate_of(const core::OffsetEstimate<Scalar>& e) {
  return e.estimate;
}
template <typename Scalar>
const core::Estimate<Scalar>& estimate_of(const core::SaturatingEstimate<Scalar>& e) {
  return e.estimate;
}

// The one run loop of every fixed-lag smoother: after each step, rows n - lag .. n get the
// window's estimates at lags 0 .. min(lag, window_samples - 1); with nothing fused (low speed)
// estimate_at_lag(0) is the kinematic estimate and the step's status says so.
template <typename Readout, typename Smoother, typename Scalar>
void run_window(Smoother* s, const std::vector<core::Sample<Scalar>>& samples, std::size_t lag,
                std::vector<EstimateRow>* rows) {
  for (std::size_t n = 0; n < samples.size(); ++n) {
    const auto out = s->step(samples[n]);
    if ((out.status & core::kStatusDiverged) != 0U) {
      // The rows the diverged window last wrote keep its numbers: mark them too.
      for (std::size_t l = 1; l <= std::min(lag, n); ++l)
        (*rows)[n - l].status |= core::kStatusDiverged;
    }
    const std::size_t deepest = out.window_samples == 0 ? 0 : std::min(lag, out.window_samples - 1);
    for (std::size_t l = 0; l <= deepest; ++l) {
      Readout e;
      if (s->estimate_at_lag(l, &e)) (*rows)[n - l] = row_of(estimate_of(e), out.status);
    }
  }
}

// Calls run(std::integral_constant<std::size_t, M>{}) for the runtime window length M in
// 1..MaxM: the one place where a window length becomes a template argument.
template <std::size_t MaxM, std::size_t M = 1, typename Run>
void with_window(std::size_t window, Run&& run) {
  if constexpr (M <= MaxM) {
    if (window == M) {
      run(std::integral_constant<std::size_t, M>{});
    } else {
      with_window<MaxM, M + 1>(window, std::forward<Run>(run));
    }
  }
}

template <typename Scalar>
core::SaturatingConfig<Scalar> saturating_config(const VehicleFile& vehicle,
                                                 const SaturatingOptions& o) {
  core::SaturatingConfig<Scalar> sc;
  if (o.tyre_mu) {
    sc.front_mu = static_cast<Scalar>(*o.tyre_mu);
    sc.rear_mu = static_cast<Scalar>(*o.tyre_mu);
  } else if (vehicle.has_tyre) {
    sc.front_mu = static_cast<Scalar>(vehicle.tyre.front.mu);
    sc.rear_mu = static_cast<Scalar>(vehicle.tyre.rear.mu);
  } else {
    throw InputError(fmt::format(
        "vehicle file '{}': no [tyre] table for the saturating-tyre smoother's friction "
        "coefficient (add one or pass --tyre-mu)",
        vehicle.name));
  }
  sc.gauss_newton_iterations = o.gauss_newton_iterations;
  sc.stiffness_walk = static_cast<Scalar>(o.stiffness_walk);
  sc.stiffness_initial = static_cast<Scalar>(o.stiffness_initial);
  sc.lateral_accel_gain = static_cast<Scalar>(o.lateral_accel_gain);
  sc.force_error_fraction = static_cast<Scalar>(o.force_error_fraction);
  sc.force_error_quadratic = static_cast<Scalar>(o.force_error_quadratic);
  return sc;
}

template <typename Scalar>
std::vector<EstimateRow> run_typed(const VehicleFile& vehicle,
                                   const std::vector<core::Sample<double>>& samples_d,
                                   const RunOptions& opt) {
  core::EstimatorConfig<Scalar> cfg = estimator_config_as<Scalar>(vehicle.estimator);
  cfg.prior_mode = opt.prior_mode;
  const std::vector<core::Sample<Scalar>> samples = convert<Scalar>(samples_d);
  std::vector<EstimateRow> rows(samples.size());
  switch (opt.kind) {
    case EstimatorKind::kFixedLag: {
      const std::size_t lag = opt.lag.value_or(opt.window - 1);
      if (opt.offset_walk_mps2) {
        core::OffsetNoise<Scalar> on;
        on.offset_walk_mps2 = static_cast<Scalar>(*opt.offset_walk_mps2);
        on.offset_initial_mps2 = static_cast<Scalar>(opt.offset_initial_mps2);
        with_window<kMaxWindow>(opt.window, [&](auto m) {
          // Heap-allocated only to keep host stacks modest for long windows.
          auto s = std::make_unique<core::OffsetFixedLagSmoother<Scalar, decltype(m)::value>>();
          if (s->configure(cfg, on) != core::kStatusOk) throw_config(s->check());
          run_window<core::OffsetEstimate<Scalar>>(s.get(), samples, lag, &rows);
        });
      } else {
        with_window<kMaxWindow>(opt.window, [&](auto m) {
          auto s = std::make_unique<core::FixedLagSmoother<Scalar, decltype(m)::value>>();
          if (s->configure(cfg) != core::kStatusOk) throw_config(s->check());
          run_window<core::Estimate<Scalar>>(s.get(), samples, lag, &rows);
        });
      }
      break;
    }
    case EstimatorKind::kSaturating: {
      const std::size_t lag = opt.lag.value_or(opt.window - 1);
      const core::SaturatingConfig<Scalar> sc = saturating_config<Scalar>(vehicle, opt.saturating);
      const auto run = [&](auto m, auto adapt) {
        if constexpr (decltype(adapt)::value && !std::is_same_v<Scalar, double>) {
          // core refuses it too (SaturatingFixedLagSmoother::configure); not instantiated here.
          throw InputError(
              "option --float: the adaptive smoother (--estimator adaptive, --adaptive) needs "
              "double; in float its beta is off by ~4.5e-3 rad");
        } else {
          auto s = std::make_unique<core::SaturatingFixedLagSmoother<Scalar, decltype(m)::value,
                                                                     decltype(adapt)::value>>();
          if (s->configure(cfg, sc) != core::kStatusOk) throw_config(s->check());
          run_window<core::SaturatingEstimate<Scalar>>(s.get(), samples, lag, &rows);
        }
      };
      with_window<kMaxSaturatingWindow>(opt.window, [&](auto m) {
        if (opt.saturating.adapt_stiffness) {
          run(m, std::true_type{});
        } else {
          run(m, std::false_type{});
        }
      });
      break;
    }
    case EstimatorKind::kKalman: {
      core::LinearKalmanFilter<Scalar> kf;
      if (kf.configure(cfg, kalman_config_as<Scalar>(vehicle.kalman)) != core::kStatusOk) {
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
      for (std::size_t n = 0; n < samples.size(); ++n) rows[n] = row_of(est[n], status[n]);
      break;
    }
  }
  return rows;
}

}  // namespace

std::vector<EstimateRow> run_estimator(const VehicleFile& vehicle,
                                       const std::vector<core::Sample<double>>& samples,
                                       const RunOptions& opt) {
  if (opt.kind == EstimatorKind::kFixedLag) {
    if (opt.window < 1 || opt.window > kMaxWindow) {
      throw InputError(fmt::format("option --window: {} is outside 1..{}", opt.window, kMaxWindow));
    }
    if (opt.lag && *opt.lag >= opt.window) {
      throw InputError(
          fmt::format("option --lag: {} must be below the window length {}", *opt.lag, opt.window));
    }
  }
  if (opt.kind == EstimatorKind::kSaturating) {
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
  return opt.use_float ? run_typed<float>(vehicle, samples, opt)
                       : run_typed<double>(vehicle, samples, opt);
}

std::string describe(const RunOptions& o) {
  switch (o.kind) {
    case EstimatorKind::kKalman:
      return "kf";
    case EstimatorKind::kBatch:
      return "batch";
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
  if (o.offset_walk_mps2) {
    return fmt::format("fgls-offset(sb={:g}) M={} lag={}", *o.offset_walk_mps2, o.window,
                       o.lag.value_or(o.window - 1));
  }
  return fmt::format("fgls-{} M={} lag={}",
                     o.prior_mode == core::PriorMode::kPaper ? "paper" : "marginal", o.window,
                     o.lag.value_or(o.window - 1));
}

}  // namespace sideslip::host
