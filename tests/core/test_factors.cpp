// Each factor's Jacobian vs central differences, and residuals vs hand values.
#include <gtest/gtest.h>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/det_math.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

const auto kCfg = sideslip::test::ferrari_config<double>(PriorMode::kMarginal);
const auto kModel = ModelConstants<double>::make(kCfg.vehicle, 0.01);
constexpr double kStep = 1e-6;

TEST(Factors, DynamicsJacobianMatchesNumericalDifferentiation) {
  const Vec2<double> xp(0.02, 0.3);
  const Vec2<double> xn(0.021, 0.31);
  Vec2<double> r;
  Mat2<double> jp;
  Mat2<double> jn;
  dynamics_factor(kModel, xp, xn, 27.0, 0.015, 4e-3, 9e-3, &r, &jp, &jn);
  for (int c = 0; c < 2; ++c) {
    Vec2<double> dp = Vec2<double>::Zero();
    dp(c) = kStep;
    Vec2<double> rp;
    Vec2<double> rm;
    dynamics_factor(kModel, Vec2<double>(xp + dp), xn, 27.0, 0.015, 4e-3, 9e-3, &rp,
                    static_cast<Mat2<double>*>(nullptr), static_cast<Mat2<double>*>(nullptr));
    dynamics_factor(kModel, Vec2<double>(xp - dp), xn, 27.0, 0.015, 4e-3, 9e-3, &rm,
                    static_cast<Mat2<double>*>(nullptr), static_cast<Mat2<double>*>(nullptr));
    const Vec2<double> num_p = (rp - rm) / (2 * kStep);
    EXPECT_NEAR(num_p(0), jp(0, c), 1e-6 * std::max(1.0, std::abs(jp(0, c))));
    EXPECT_NEAR(num_p(1), jp(1, c), 1e-6 * std::max(1.0, std::abs(jp(1, c))));
    dynamics_factor(kModel, xp, Vec2<double>(xn + dp), 27.0, 0.015, 4e-3, 9e-3, &rp,
                    static_cast<Mat2<double>*>(nullptr), static_cast<Mat2<double>*>(nullptr));
    dynamics_factor(kModel, xp, Vec2<double>(xn - dp), 27.0, 0.015, 4e-3, 9e-3, &rm,
                    static_cast<Mat2<double>*>(nullptr), static_cast<Mat2<double>*>(nullptr));
    const Vec2<double> num_n = (rp - rm) / (2 * kStep);
    EXPECT_NEAR(num_n(0), jn(0, c), 1e-6 * std::max(1.0, std::abs(jn(0, c))));
    EXPECT_NEAR(num_n(1), jn(1, c), 1e-6 * std::max(1.0, std::abs(jn(1, c))));
  }
}

TEST(Factors, DynamicsResidualMatchesPaperEquation) {
  // e_beta = beta_k - beta_{k-1} - dt[-(Cf+Cr)/(m u) beta - ((Cf lf - Cr lr)/(m u^2) + 1) r
  //          + Cf delta/(m u)], written out by hand from paper eq. (6a, 6b).
  const double m = 982, jz = 1605.4145166666665, lf = 1.33, lr = 1.07, cf = 0.7e5, cr = 1.2e5;
  const double u = 27.0, d = 0.015, dt = 0.01;
  const double b0 = 0.02, r0 = 0.3, b1 = 0.021, r1 = 0.31;
  const double eb = b1 - b0 -
                    dt * (-(cf + cr) / (m * u) * b0 - ((cf * lf - cr * lr) / (m * u * u) + 1) * r0 +
                          cf * d / (m * u));
  const double er = r1 - r0 -
                    dt * (-(cf * lf - cr * lr) / jz * b0 -
                          (cf * lf * lf + cr * lr * lr) / (jz * u) * r0 + cf * lf * d / jz);
  Vec2<double> r;
  dynamics_factor(kModel, Vec2<double>(b0, r0), Vec2<double>(b1, r1), u, d, 4e-3, 9e-3, &r,
                  static_cast<Mat2<double>*>(nullptr), static_cast<Mat2<double>*>(nullptr));
  EXPECT_NEAR(r(0), eb / 4e-3, 1e-12);
  EXPECT_NEAR(r(1), er / 9e-3, 1e-12);
}

TEST(Factors, LateralAccelAndYawRateJacobiansMatchNumericalDifferentiation) {
  const Vec2<double> x(-0.01, 0.4);
  double r = 0;
  RowVec2<double> j;
  lateral_accel_factor(kModel, x, 3.2, 31.0, 0.02, 7.0, &r, &j);
  // Hand value (paper eq. 6d): e = ay + (Cf+Cr)/m beta + (Cf lf - Cr lr)/(m u) r - Cf/m delta.
  const double m = 982, lf = 1.33, lr = 1.07, cf = 0.7e5, cr = 1.2e5;
  const double e =
      3.2 + (cf + cr) / m * -0.01 + (cf * lf - cr * lr) / (m * 31.0) * 0.4 - cf / m * 0.02;
  EXPECT_NEAR(r, e / 7.0, 1e-12);
  double yr = 0;
  RowVec2<double> yj;
  yaw_rate_factor(x, 0.45, 1e-2, &yr, &yj);
  EXPECT_NEAR(yr, (0.45 - 0.4) / 1e-2, 1e-12);
  for (int c = 0; c < 2; ++c) {
    Vec2<double> dx = Vec2<double>::Zero();
    dx(c) = kStep;
    double rp = 0;
    double rm = 0;
    lateral_accel_factor(kModel, Vec2<double>(x + dx), 3.2, 31.0, 0.02, 7.0, &rp,
                         static_cast<RowVec2<double>*>(nullptr));
    lateral_accel_factor(kModel, Vec2<double>(x - dx), 3.2, 31.0, 0.02, 7.0, &rm,
                         static_cast<RowVec2<double>*>(nullptr));
    EXPECT_NEAR((rp - rm) / (2 * kStep), j(c), 1e-6 * std::max(1.0, std::abs(j(c))));
    yaw_rate_factor(Vec2<double>(x + dx), 0.45, 1e-2, &rp, static_cast<RowVec2<double>*>(nullptr));
    yaw_rate_factor(Vec2<double>(x - dx), 0.45, 1e-2, &rm, static_cast<RowVec2<double>*>(nullptr));
    EXPECT_NEAR((rp - rm) / (2 * kStep), yj(c), 1e-6);
  }
}

TEST(Factors, PriorJacobian) {
  Vec2<double> r;
  Mat2<double> j;
  prior_factor(Vec2<double>(0.1, 0.2), Vec2<double>(0.05, 0.1), 0.5, 2.0, &r, &j);
  EXPECT_NEAR(r(0), 0.1, 1e-15);
  EXPECT_NEAR(r(1), 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(j(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(j(1, 1), 0.5);
  EXPECT_DOUBLE_EQ(j(0, 1), 0.0);
}

TEST(DetMath, TanAndAtanAgreeWithLibm) {
  for (double x = -1.2; x <= 1.2; x += 0.001) {
    EXPECT_NEAR(det_tan(x), std::tan(x), 4e-15 * std::max(1.0, std::abs(std::tan(x)))) << x;
  }
  for (double y = -50.0; y <= 50.0; y += 0.01) {
    EXPECT_NEAR(det_atan(y), std::atan(y), 4e-16 * 4) << y;
  }
  EXPECT_NEAR(det_atan(1e30), std::atan(1e30), 1e-15);
  EXPECT_NEAR(det_atan(0.0), 0.0, 0.0);
  for (float y = -5.0F; y <= 5.0F; y += 0.01F) {
    EXPECT_NEAR(det_atan(y), std::atan(y), 3e-7F) << y;
  }
}

TEST(Model, KinematicBetaMatchesFormula) {
  for (double d = -0.6; d <= 0.6; d += 0.05) {
    EXPECT_NEAR(kinematic_beta(kModel, d), std::atan(1.07 * std::tan(d) / 2.4), 1e-14);
  }
}

}  // namespace
