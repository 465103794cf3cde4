// Internal to run_estimators*.cpp: the shared run loop and the per-family runners.
// Each family is explicitly instantiated in its own translation unit
// (run_fixed_lag.cpp, run_saturating.cpp, run_adaptive.cpp), one smoother per family and
// scalar: the window length is a run-time setting within each smoother's capacity.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "host/run_estimators.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/offset_smoother.hpp"
#include "sideslip/core/sideslip.hpp"

namespace sideslip::host::detail {

template <typename Scalar>
EstimateRow row_of(const core::Estimate<Scalar>& e, core::Status status) {
  EstimateRow r;
  r.beta_rad = static_cast<double>(e.state.beta_rad);
  r.yaw_rate_radps = static_cast<double>(e.state.yaw_rate_radps);
  r.beta_sigma_rad = static_cast<double>(e.beta_sigma_rad);
  r.status = status;
  return r;
}

[[noreturn]] inline void throw_config(const core::ParamCheck& c) {
  throw InputError(fmt::format("configuration: '{}' {}", c.bad_field ? c.bad_field : "?",
                               c.reason ? c.reason : "is invalid"));
}

// The model band, the mismatch floor and the believed road friction of RunOptions onto a monitor's
// settings (unset: the core's defaults; no road friction: the friction gate is off).
template <typename Scalar>
void apply_monitor_options(const RunOptions& opt, core::ConsistencyMonitorConfig<Scalar>* mc) {
  if (opt.road_mu) mc->friction_mu = static_cast<Scalar>(*opt.road_mu);
  if (opt.model_sigma_base_rad) {
    mc->model_sigma_base_rad = static_cast<Scalar>(*opt.model_sigma_base_rad);
  }
  if (opt.model_sigma_rear_slip_fraction) {
    mc->model_sigma_rear_slip_fraction = static_cast<Scalar>(*opt.model_sigma_rear_slip_fraction);
  }
  if (opt.mismatch_sigma_floor_rad) {
    mc->mismatch_sigma_floor_rad = static_cast<Scalar>(*opt.mismatch_sigma_floor_rad);
  }
  if (opt.mismatch_sigma_fraction) {
    mc->mismatch_sigma_fraction = static_cast<Scalar>(*opt.mismatch_sigma_fraction);
  }
}

// The one run loop of every fixed-lag smoother: after each step, rows n - lag .. n get the
// window's estimates at lags 0 .. min(lag, window_samples - 1); with nothing fused (low speed)
// estimate_at_lag(0) is the kinematic estimate and the step's status says so.
template <typename Smoother, typename Scalar>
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
      core::Estimate<Scalar> e;
      if (s->estimate_at_lag(l, &e)) (*rows)[n - l] = row_of(e, out.status);
    }
  }
}

// The runners: each fills rows (one per sample) for options already checked by
// run_estimator (window, lag); a configuration the smoother refuses throws InputError.
template <typename Scalar>
void run_fixed_lag(const core::EstimatorConfig<Scalar>& cfg,
                   const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
                   std::vector<EstimateRow>* rows);
template <typename Scalar>
void run_offset(const core::EstimatorConfig<Scalar>& cfg, const core::OffsetNoise<Scalar>& on,
                const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
                std::vector<EstimateRow>* rows);
// The saturating smoother's settings from the vehicle's [tyre] table and the options
// (run_saturating.cpp).
template <typename Scalar>
core::SaturatingConfig<Scalar> saturating_config(const VehicleFile& vehicle,
                                                 const SaturatingOptions& o);

// The saturating-tyre smoother, with fixed stiffness (kAdapt false: run_saturating.cpp, float and
// double) or adapting it online (kAdapt true: run_adaptive.cpp, double only; core refuses float).
template <typename Scalar, bool kAdapt>
void run_saturating(const VehicleFile& vehicle, const core::EstimatorConfig<Scalar>& cfg,
                    const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
                    std::vector<EstimateRow>* rows) {
  const std::size_t lag = opt.lag.value_or(opt.window - 1);
  core::SaturatingConfig<Scalar> sc = saturating_config<Scalar>(vehicle, opt.saturating);
  apply_monitor_options(opt, &sc.monitor);
  // One instantiation of capacity kMaxSaturatingWindow serves every window length.
  auto s =
      std::make_unique<core::SaturatingFixedLagSmoother<Scalar, kMaxSaturatingWindow, kAdapt>>();
  if (s->configure(cfg, sc, opt.window) != core::kStatusOk) throw_config(s->check());
  run_window(s.get(), samples, lag, rows);
}

// The blend of the Kalman filter and the saturating smoother at lag 0 (run_saturating.cpp,
// float and double).
template <typename Scalar>
void run_blend(const VehicleFile& vehicle, const core::EstimatorConfig<Scalar>& cfg,
               const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
               std::vector<EstimateRow>* rows);

// Instantiated once each, in the files named above (not in every includer).
extern template void run_saturating<float, false>(const VehicleFile&,
                                                  const core::EstimatorConfig<float>&,
                                                  const std::vector<core::Sample<float>>&,
                                                  const RunOptions&, std::vector<EstimateRow>*);
extern template void run_saturating<double, false>(const VehicleFile&,
                                                   const core::EstimatorConfig<double>&,
                                                   const std::vector<core::Sample<double>>&,
                                                   const RunOptions&, std::vector<EstimateRow>*);
extern template void run_saturating<double, true>(const VehicleFile&,
                                                  const core::EstimatorConfig<double>&,
                                                  const std::vector<core::Sample<double>>&,
                                                  const RunOptions&, std::vector<EstimateRow>*);

}  // namespace sideslip::host::detail
