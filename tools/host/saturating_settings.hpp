// The saturating-tyre smoother's run settings from the vehicle file's [nonlinear] table, so that
// the CLI, the scripts and the tests take the tuned values from one place (the vehicle file).
#pragma once

#include <cstddef>

#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"

namespace sideslip::host {

// [nonlinear]'s settings as RunOptions of the saturating smoother (kSaturating).
inline RunOptions saturating_run(const VehicleFile& v, bool adapt_stiffness, std::size_t lag,
                                 std::size_t window = 5) {
  const NonlinearSettings& n = v.nonlinear;
  RunOptions o;
  o.kind = EstimatorKind::kSaturating;
  o.window = window;
  o.lag = lag;
  o.saturating.tyre_mu = n.tyre_mu;
  o.saturating.gauss_newton_iterations = static_cast<int>(n.gauss_newton_iterations);
  o.saturating.adapt_stiffness = adapt_stiffness;
  o.saturating.stiffness_walk = n.stiffness_walk;
  o.saturating.stiffness_initial = n.stiffness_initial;
  o.saturating.lateral_accel_gain = n.lateral_accel_gain;
  o.saturating.force_error_fraction = n.force_error_fraction;
  o.saturating.force_error_quadratic = n.force_error_quadratic;
  return o;
}

// The vehicle as the saturating smoother sees it: the factor noise of [nonlinear] (which is
// [factor_noise] where [nonlinear] does not set it).
inline VehicleFile saturating_vehicle(const VehicleFile& v) {
  VehicleFile s = v;
  s.estimator.noise = v.nonlinear.noise;
  return s;
}

}  // namespace sideslip::host
