// The saturating-tyre Gauss-Newton smoother of run_estimator with fixed stiffness, window
// 1..10, float and double (run_estimators_detail.hpp says why this is its own file).
#include "host/run_estimators_detail.hpp"

namespace sideslip::host::detail {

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
void run_blend(const VehicleFile& vehicle, const core::EstimatorConfig<Scalar>& cfg,
               const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
               std::vector<EstimateRow>* rows) {
  const firmware::BlendEcuOptions<Scalar> o = blend_options_for<Scalar>(vehicle, opt);
  auto b = std::make_unique<core::KalmanSaturatingBlend<Scalar, kMaxSaturatingWindow>>();
  if (b->configure(cfg, o.kalman, o.saturating, o.blend, o.saturating_window) != core::kStatusOk) {
    throw_config(b->check());
  }
  for (std::size_t n = 0; n < samples.size(); ++n) {
    const core::BlendOutput<Scalar> out = b->step(samples[n]);
    (*rows)[n] = row_of(out.estimate, out.status);
  }
}

template void run_blend<float>(const VehicleFile&, const core::EstimatorConfig<float>&,
                               const std::vector<core::Sample<float>>&, const RunOptions&,
                               std::vector<EstimateRow>*);
template void run_blend<double>(const VehicleFile&, const core::EstimatorConfig<double>&,
                                const std::vector<core::Sample<double>>&, const RunOptions&,
                                std::vector<EstimateRow>*);
template core::SaturatingConfig<float> saturating_config<float>(const VehicleFile&,
                                                                const SaturatingOptions&);
template core::SaturatingConfig<double> saturating_config<double>(const VehicleFile&,
                                                                  const SaturatingOptions&);
template void run_saturating<float, false>(const VehicleFile&, const core::EstimatorConfig<float>&,
                                           const std::vector<core::Sample<float>>&,
                                           const RunOptions&, std::vector<EstimateRow>*);
template void run_saturating<double, false>(const VehicleFile&,
                                            const core::EstimatorConfig<double>&,
                                            const std::vector<core::Sample<double>>&,
                                            const RunOptions&, std::vector<EstimateRow>*);

}  // namespace sideslip::host::detail

namespace sideslip::host {

template <typename Scalar>
firmware::BlendEcuOptions<Scalar> blend_options_for(const VehicleFile& vehicle,
                                                    const RunOptions& opt) {
  firmware::BlendEcuOptions<Scalar> o;
  o.kalman = kalman_config_as<Scalar>(vehicle.kalman);
  detail::apply_monitor_options(opt, &o.kalman.monitor);
  o.saturating = detail::saturating_config<Scalar>(vehicle, opt.saturating);
  detail::apply_monitor_options(opt, &o.saturating.monitor);
  // Unset: the core's default (with_file_settings has put the file's [blend] weight in opt).
  if (opt.blend_linear_weight) {
    o.blend.linear_weight = static_cast<Scalar>(*opt.blend_linear_weight);
  }
  if (opt.blend_sigma_power) o.blend.sigma_power = *opt.blend_sigma_power;
  if (opt.blend_friction_margin) {
    o.blend.friction_margin = static_cast<Scalar>(*opt.blend_friction_margin);
  }
  o.saturating_window = opt.window;
  return o;
}

template firmware::BlendEcuOptions<float> blend_options_for<float>(const VehicleFile&,
                                                                   const RunOptions&);
template firmware::BlendEcuOptions<double> blend_options_for<double>(const VehicleFile&,
                                                                     const RunOptions&);

}  // namespace sideslip::host
