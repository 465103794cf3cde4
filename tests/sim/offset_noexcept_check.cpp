// Compiled with -fno-exceptions -fno-rtti (tests/sim/CMakeLists.txt): the
// 3-state smoother builds as on the ECU, float and double.
#include "sideslip/core/offset_smoother.hpp"

template class sideslip::core::FixedLagWindow<sideslip::core::OffsetWindowModel<float>, 5>;
template class sideslip::core::FixedLagWindow<sideslip::core::OffsetWindowModel<double>, 5>;
