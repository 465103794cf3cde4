// Single-track (bicycle) vehicle parameters, SI units, with validation.
#pragma once

#include <cmath>

namespace sideslip::core {

template <typename Scalar>
struct VehicleParams {
  Scalar mass_kg{0};
  Scalar yaw_inertia_kgm2{0};               // J_z
  Scalar cog_to_front_axle_m{0};            // l_f
  Scalar cog_to_rear_axle_m{0};             // l_r
  Scalar cornering_stiffness_front_npr{0};  // C_f, N/rad, whole axle
  Scalar cornering_stiffness_rear_npr{0};   // C_r, N/rad, whole axle
  Scalar steering_ratio{1};                 // hand-wheel angle / road-wheel angle

  Scalar wheelbase_m() const { return cog_to_front_axle_m + cog_to_rear_axle_m; }
};

// Result of validation: nullptr when valid, else the name of the first bad field.
struct ParamCheck {
  const char* bad_field{nullptr};
  const char* reason{nullptr};
  bool ok() const { return bad_field == nullptr; }
};

namespace detail {
template <typename Scalar>
bool positive_finite(Scalar v) {
  return std::isfinite(v) && v > Scalar(0);
}
// lo <= v <= hi, false for NaN.
template <typename Scalar>
bool within(Scalar v, Scalar lo, Scalar hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}
}  // namespace detail

// Physical plausibility limits are generous (a kart to a heavy truck) but
// catch unit mistakes such as grams, kN/deg or mm, and values no car has (a 1e-300 kg mass
// passes "> 0" and leaves the model without an estimate on every sample).
template <typename Scalar>
ParamCheck validate(const VehicleParams<Scalar>& p) {
  using detail::within;
  if (!within(p.mass_kg, Scalar(50), Scalar(60000))) {
    return {"mass_kg", "must be in [50, 60000] kg"};
  }
  if (!within(p.yaw_inertia_kgm2, Scalar(5), Scalar(1e6))) {
    return {"yaw_inertia_kgm2", "must be in [5, 1e6] kg*m^2"};
  }
  if (!within(p.cog_to_front_axle_m, Scalar(0.05), Scalar(10))) {
    return {"cog_to_front_axle_m", "must be in [0.05, 10] m"};
  }
  if (!within(p.cog_to_rear_axle_m, Scalar(0.05), Scalar(10))) {
    return {"cog_to_rear_axle_m", "must be in [0.05, 10] m"};
  }
  if (!within(p.cornering_stiffness_front_npr, Scalar(500), Scalar(5e6))) {
    return {"cornering_stiffness_front_npr", "must be in [500, 5e6] N/rad"};
  }
  if (!within(p.cornering_stiffness_rear_npr, Scalar(500), Scalar(5e6))) {
    return {"cornering_stiffness_rear_npr", "must be in [500, 5e6] N/rad"};
  }
  if (!within(p.steering_ratio, Scalar(0.5), Scalar(100))) {
    return {"steering_ratio", "must be in [0.5, 100]"};
  }
  return {};
}

}  // namespace sideslip::core
