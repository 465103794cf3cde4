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
}  // namespace detail

// Physical plausibility limits are generous (a kart to a heavy truck) but
// catch unit mistakes such as grams or kN/deg.
template <typename Scalar>
ParamCheck validate(const VehicleParams<Scalar>& p) {
  using detail::positive_finite;
  if (!positive_finite(p.mass_kg) || p.mass_kg > Scalar(60000)) {
    return {"mass_kg", "must be finite, > 0 and <= 60000 kg"};
  }
  if (!positive_finite(p.yaw_inertia_kgm2) || p.yaw_inertia_kgm2 > Scalar(1e6)) {
    return {"yaw_inertia_kgm2", "must be finite, > 0 and <= 1e6 kg*m^2"};
  }
  if (!positive_finite(p.cog_to_front_axle_m) || p.cog_to_front_axle_m > Scalar(10)) {
    return {"cog_to_front_axle_m", "must be finite, > 0 and <= 10 m"};
  }
  if (!positive_finite(p.cog_to_rear_axle_m) || p.cog_to_rear_axle_m > Scalar(10)) {
    return {"cog_to_rear_axle_m", "must be finite, > 0 and <= 10 m"};
  }
  if (!positive_finite(p.cornering_stiffness_front_npr) ||
      p.cornering_stiffness_front_npr > Scalar(5e6)) {
    return {"cornering_stiffness_front_npr", "must be finite, > 0 and <= 5e6 N/rad"};
  }
  if (!positive_finite(p.cornering_stiffness_rear_npr) ||
      p.cornering_stiffness_rear_npr > Scalar(5e6)) {
    return {"cornering_stiffness_rear_npr", "must be finite, > 0 and <= 5e6 N/rad"};
  }
  if (!positive_finite(p.steering_ratio) || p.steering_ratio > Scalar(100)) {
    return {"steering_ratio", "must be finite, > 0 and <= 100"};
  }
  return {};
}

}  // namespace sideslip::core
