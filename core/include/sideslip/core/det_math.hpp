// Deterministic elementary functions for the estimate path.
//
// Why: libm's tan/atan are not correctly rounded and differ between glibc,
// newlib and picolibc, which would break bit-exact replays across targets.
// These use only +, -, *, / and sqrt (IEEE-754 correctly rounded) in a fixed
// order, so every target computes the same bits.
#pragma once

#include <cmath>

namespace sideslip::core {

namespace detail {
// sin(x) / cos(x) from their Taylor series; accurate to double epsilon for |x| <= 0.6.
template <typename Scalar>
Scalar tan_series(Scalar x) {
  const Scalar x2 = x * x;
  // sin: x - x^3/3! + ... - x^15/15! ; cos: 1 - x^2/2! + ... + x^16/16!
  Scalar s = Scalar(1) / Scalar(1307674368000.0);  // 1/15!
  s = Scalar(1) / Scalar(6227020800.0) - x2 * s;   // 1/13!
  s = Scalar(1) / Scalar(39916800.0) - x2 * s;     // 1/11!
  s = Scalar(1) / Scalar(362880.0) - x2 * s;       // 1/9!
  s = Scalar(1) / Scalar(5040.0) - x2 * s;         // 1/7!
  s = Scalar(1) / Scalar(120.0) - x2 * s;          // 1/5!
  s = Scalar(1) / Scalar(6.0) - x2 * s;            // 1/3!
  s = Scalar(1) - x2 * s;
  s = x * s;
  Scalar c = Scalar(1) / Scalar(20922789888000.0);  // 1/16!
  c = Scalar(1) / Scalar(87178291200.0) - x2 * c;   // 1/14!
  c = Scalar(1) / Scalar(479001600.0) - x2 * c;     // 1/12!
  c = Scalar(1) / Scalar(3628800.0) - x2 * c;       // 1/10!
  c = Scalar(1) / Scalar(40320.0) - x2 * c;         // 1/8!
  c = Scalar(1) / Scalar(720.0) - x2 * c;           // 1/6!
  c = Scalar(1) / Scalar(24.0) - x2 * c;            // 1/4!
  c = Scalar(1) / Scalar(2.0) - x2 * c;             // 1/2!
  c = Scalar(1) - x2 * c;
  return s / c;
}
}  // namespace detail

// tan(x) for |x| <= 1.2 rad (inputs are clamped to that range; a road-wheel
// angle beyond it is rejected long before): tan(x) = 2t / (1 - t^2) with
// t = tan(x/2), so the series only sees |x/2| <= 0.6.
template <typename Scalar>
Scalar det_tan(Scalar x) {
  const Scalar limit = Scalar(1.2);
  if (x > limit) x = limit;
  if (x < -limit) x = -limit;
  const Scalar t = detail::tan_series(x / Scalar(2));
  return Scalar(2) * t / (Scalar(1) - t * t);
}

// atan(y) for any finite y: argument halving atan(y) = 2 atan(y / (1 + sqrt(1 + y^2)))
// three times brings |y| below 0.2 for |y| <= 1 after the reciprocal reduction.
template <typename Scalar>
Scalar det_atan(Scalar y) {
  const Scalar half_pi = Scalar(1.57079632679489661923);
  bool invert = false;
  Scalar sign = Scalar(1);
  if (y < Scalar(0)) {
    sign = Scalar(-1);
    y = -y;
  }
  if (y > Scalar(1)) {
    y = Scalar(1) / y;
    invert = true;
  }
  for (int i = 0; i < 3; ++i) {
    y = y / (Scalar(1) + std::sqrt(Scalar(1) + y * y));
  }
  // |y| <= tan(pi/32) ~ 0.0985: series to y^15 is below double epsilon.
  const Scalar y2 = y * y;
  Scalar p = Scalar(1) / Scalar(15);
  p = Scalar(1) / Scalar(13) - y2 * p;
  p = Scalar(1) / Scalar(11) - y2 * p;
  p = Scalar(1) / Scalar(9) - y2 * p;
  p = Scalar(1) / Scalar(7) - y2 * p;
  p = Scalar(1) / Scalar(5) - y2 * p;
  p = Scalar(1) / Scalar(3) - y2 * p;
  p = Scalar(1) - y2 * p;
  Scalar a = Scalar(8) * y * p;
  if (invert) a = half_pi - a;
  return sign * a;
}

}  // namespace sideslip::core
