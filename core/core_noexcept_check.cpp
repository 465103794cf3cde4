// Instantiates every estimator in float and double in a translation unit built
// with -fno-exceptions -fno-rtti, proving core/ needs neither.
#include "sideslip/core/sideslip.hpp"

template class sideslip::core::FixedLagWindow<sideslip::core::BicycleWindowModel<float>, 5>;
template class sideslip::core::FixedLagWindow<sideslip::core::BicycleWindowModel<double>, 5>;
template class sideslip::core::FixedLagWindow<sideslip::core::BicycleWindowModel<float, false>, 5>;
template class sideslip::core::BatchSmoother<float>;
template class sideslip::core::BatchSmoother<double>;
template class sideslip::core::LinearKalmanFilter<float>;
template class sideslip::core::LinearKalmanFilter<double>;

#include "sideslip/core/nonlinear_smoother.hpp"

template class sideslip::core::FixedLagWindow<
    sideslip::core::SaturatingWindowModel<float, false, 8>, 5>;
template class sideslip::core::FixedLagWindow<
    sideslip::core::SaturatingWindowModel<double, false, 8>, 5>;
template class sideslip::core::FixedLagWindow<sideslip::core::SaturatingWindowModel<float, true, 8>,
                                              5>;
template class sideslip::core::FixedLagWindow<
    sideslip::core::SaturatingWindowModel<double, true, 8>, 5>;
