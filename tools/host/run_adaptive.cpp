// The saturating-tyre smoother with online stiffness adaptation (state [beta, r, s_f, s_r]),
// window 1..10, double only (run_estimators_detail.hpp says why this is its own file).
#include "host/run_estimators_detail.hpp"

namespace sideslip::host::detail {

template void run_saturating<double, true>(const VehicleFile&, const core::EstimatorConfig<double>&,
                                           const std::vector<core::Sample<double>>&,
                                           const RunOptions&, std::vector<EstimateRow>*);

}  // namespace sideslip::host::detail
