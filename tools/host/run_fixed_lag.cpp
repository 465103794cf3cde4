// The linear fixed-lag smoothers of run_estimator: [beta, r] (fixed_lag_smoother.hpp) and
// [beta, r, b_ay] with a lateral-acceleration offset (offset_smoother.hpp), float and double.
// One instantiation of capacity kMaxWindow serves every window length 1..20 (chosen at
// configure): the window's arithmetic does not depend on its capacity.
#include <memory>

#include "host/run_estimators_detail.hpp"
#include "sideslip/core/offset_smoother.hpp"

namespace sideslip::host::detail {

template <typename Scalar>
void run_fixed_lag(const core::EstimatorConfig<Scalar>& cfg,
                   const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
                   std::vector<EstimateRow>* rows) {
  const std::size_t lag = opt.lag.value_or(opt.window - 1);
  // Heap-allocated only to keep host stacks modest for long windows.
  auto s = std::make_unique<core::FixedLagSmoother<Scalar, kMaxWindow>>();
  typename core::BicycleWindowModel<Scalar>::Settings settings;
  settings.monitor.enabled = opt.consistency_monitor;
  apply_monitor_options(opt, &settings.monitor);
  if (s->configure(cfg, settings, opt.window) != core::kStatusOk) throw_config(s->check());
  run_window(s.get(), samples, lag, rows);
}

template <typename Scalar>
void run_offset(const core::EstimatorConfig<Scalar>& cfg, const core::OffsetNoise<Scalar>& on,
                const std::vector<core::Sample<Scalar>>& samples, const RunOptions& opt,
                std::vector<EstimateRow>* rows) {
  const std::size_t lag = opt.lag.value_or(opt.window - 1);
  auto s = std::make_unique<core::OffsetFixedLagSmoother<Scalar, kMaxWindow>>();
  core::OffsetSettings<Scalar> settings(on);
  settings.monitor.enabled = opt.consistency_monitor;
  apply_monitor_options(opt, &settings.monitor);
  if (s->configure(cfg, settings, opt.window) != core::kStatusOk) throw_config(s->check());
  run_window(s.get(), samples, lag, rows);
}

template void run_fixed_lag<float>(const core::EstimatorConfig<float>&,
                                   const std::vector<core::Sample<float>>&, const RunOptions&,
                                   std::vector<EstimateRow>*);
template void run_fixed_lag<double>(const core::EstimatorConfig<double>&,
                                    const std::vector<core::Sample<double>>&, const RunOptions&,
                                    std::vector<EstimateRow>*);
template void run_offset<float>(const core::EstimatorConfig<float>&,
                                const core::OffsetNoise<float>&,
                                const std::vector<core::Sample<float>>&, const RunOptions&,
                                std::vector<EstimateRow>*);
template void run_offset<double>(const core::EstimatorConfig<double>&,
                                 const core::OffsetNoise<double>&,
                                 const std::vector<core::Sample<double>>&, const RunOptions&,
                                 std::vector<EstimateRow>*);

}  // namespace sideslip::host::detail
