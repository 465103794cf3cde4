// Instantiates every estimator in float and double in a translation unit built
// with -fno-exceptions -fno-rtti, proving core/ needs neither.
#include "sideslip/core/sideslip.hpp"

template class sideslip::core::FixedLagWindow<sideslip::core::BicycleWindowModel<float>, 5>;
template class sideslip::core::FixedLagWindow<sideslip::core::BicycleWindowModel<double>, 5>;
template class sideslip::core::BatchSmoother<float>;
template class sideslip::core::BatchSmoother<double>;
template class sideslip::core::LinearKalmanFilter<float>;
template class sideslip::core::LinearKalmanFilter<double>;

#include "sideslip/core/nonlinear_smoother.hpp"

template class sideslip::core::SaturatingFixedLagSmoother<float, 5, false>;
template class sideslip::core::SaturatingFixedLagSmoother<double, 5, false>;
template class sideslip::core::SaturatingFixedLagSmoother<float, 5, true>;
template class sideslip::core::SaturatingFixedLagSmoother<double, 5, true>;
