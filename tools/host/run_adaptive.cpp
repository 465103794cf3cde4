// The saturating-tyre smoother with online stiffness adaptation (state [beta, r, s_f, s_r]),
// window 1..10, double only (run_estimators_detail.hpp says why this is its own file).
#include <memory>

#include "host/run_estimators_detail.hpp"

namespace sideslip::host::detail {

void run_adaptive(const VehicleFile& vehicle, const core::EstimatorConfig<double>& cfg,
                  const std::vector<core::Sample<double>>& samples, const RunOptions& opt,
                  std::vector<EstimateRow>* rows) {
  const std::size_t lag = opt.lag.value_or(opt.window - 1);
  const core::SaturatingConfig<double> sc = saturating_config<double>(vehicle, opt.saturating);
  with_window<kMaxSaturatingWindow>(opt.window, [&](auto m) {
    auto s = std::make_unique<core::SaturatingFixedLagSmoother<double, decltype(m)::value, true>>();
    if (s->configure(cfg, sc) != core::kStatusOk) throw_config(s->check());
    run_window<core::SaturatingEstimate<double>>(s.get(), samples, lag, rows);
  });
}

}  // namespace sideslip::host::detail
