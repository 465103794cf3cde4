// Fixed-size Eigen types used throughout core/ (never dynamic, never heap).
#pragma once

#include <Eigen/Core>

// Determinism: Eigen's vectorised multiply-add is the fused instruction wherever the target has
// one (NEON with __ARM_FEATURE_FMA, x86 with -mfma), whatever -ffp-contract says, and the same
// input would then give other bits than on every other target. The build defines
// EIGEN_DONT_VECTORIZE where that happens (core/CMakeLists.txt: aarch64); a build that vectorises
// with FMA anyway stops here.
#if defined(EIGEN_VECTORIZE_FMA) || (defined(EIGEN_VECTORIZE_NEON) && defined(__ARM_FEATURE_FMA))
#error "Eigen vectorises with fused multiply-add here: define EIGEN_DONT_VECTORIZE (bit-exactness)"
#endif

namespace sideslip::core {

template <typename Scalar>
using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
template <typename Scalar>
using Mat2 = Eigen::Matrix<Scalar, 2, 2>;
template <typename Scalar>
using RowVec2 = Eigen::Matrix<Scalar, 1, 2>;

// State of the single-track model: [beta_rad, yaw_rate_radps].
template <typename Scalar>
struct State {
  Scalar beta_rad{0};
  Scalar yaw_rate_radps{0};
};

// One synchronous input sample as the ESC delivers it (road-wheel steering angle).
template <typename Scalar>
struct Sample {
  Scalar speed_mps{0};           // u, longitudinal speed at the CoG
  Scalar steering_angle_rad{0};  // delta, road-wheel angle (hand-wheel / steering ratio)
  Scalar lateral_accel_mps2{0};  // a_y at the CoG
  Scalar yaw_rate_radps{0};      // r, gyro
};

template <typename Scalar>
struct Estimate {
  State<Scalar> state{};
  Scalar beta_sigma_rad{0};  // 1 sigma of beta from the window's marginal covariance
};

}  // namespace sideslip::core
