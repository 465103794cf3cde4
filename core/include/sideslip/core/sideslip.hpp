// Umbrella header for core/.
#pragma once

#include "sideslip/core/batch_smoother.hpp"
#include "sideslip/core/fixed_lag_smoother.hpp"
#include "sideslip/core/kalman_filter.hpp"
