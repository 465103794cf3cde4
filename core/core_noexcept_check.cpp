// Instantiates every estimator in float and double in a translation unit built
// with -fno-exceptions -fno-rtti, proving core/ needs neither.
#include "sideslip/core/sideslip.hpp"

template class sideslip::core::FixedLagSmoother<float, 5>;
template class sideslip::core::FixedLagSmoother<double, 5>;
template class sideslip::core::BatchSmoother<float>;
template class sideslip::core::BatchSmoother<double>;
template class sideslip::core::LinearKalmanFilter<float>;
template class sideslip::core::LinearKalmanFilter<double>;
