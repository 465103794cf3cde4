// Bus units <-> SI. The DBC (and so the generated codec) carries what production ESC and
// steering-angle sensors send: deg/s, deg, km/h, m/s^2. The estimator works in rad/s, rad, m/s;
// firmware converts at the boundary with these helpers (one multiplication each, deterministic).
#pragma once

namespace sideslip::hal {

template <typename Scalar>
constexpr Scalar kRadPerDeg = static_cast<Scalar>(3.14159265358979323846 / 180.0);
template <typename Scalar>
constexpr Scalar kDegPerRad = static_cast<Scalar>(180.0 / 3.14159265358979323846);
template <typename Scalar>
constexpr Scalar kMpsPerKph = static_cast<Scalar>(1.0 / 3.6);
template <typename Scalar>
constexpr Scalar kKphPerMps = static_cast<Scalar>(3.6);

template <typename Scalar>
constexpr Scalar deg_to_rad(Scalar deg) {
  return deg * kRadPerDeg<Scalar>;
}
template <typename Scalar>
constexpr Scalar rad_to_deg(Scalar rad) {
  return rad * kDegPerRad<Scalar>;
}
// Same factor for rates: deg/s -> rad/s.
template <typename Scalar>
constexpr Scalar degps_to_radps(Scalar degps) {
  return degps * kRadPerDeg<Scalar>;
}
template <typename Scalar>
constexpr Scalar radps_to_degps(Scalar radps) {
  return radps * kDegPerRad<Scalar>;
}
template <typename Scalar>
constexpr Scalar kph_to_mps(Scalar kph) {
  return kph * kMpsPerKph<Scalar>;
}
template <typename Scalar>
constexpr Scalar mps_to_kph(Scalar mps) {
  return mps * kKphPerMps<Scalar>;
}

}  // namespace sideslip::hal
