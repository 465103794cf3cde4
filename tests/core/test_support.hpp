// Shared helpers for the core tests: the Stanford lap, the 250 LM
// configuration, synthetic drives and an independent dense reference solver.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sideslip/core/bicycle_model.hpp"
#include "sideslip/core/config.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::test {

// The Stanford data are found through the CMake cache variable
// SIDESLIP_STANFORD_DIR. Missing data fail under CI=true and skip elsewhere.
inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

inline std::filesystem::path stanford_dir() {
  return SIDESLIP_STANFORD_DIR;
}

#define SIDESLIP_REQUIRE_STANFORD()                                                      \
  do {                                                                                   \
    if (!std::filesystem::exists(::sideslip::test::stanford_dir() / "t.txt")) {          \
      if (::sideslip::test::in_ci()) {                                                   \
        FAIL() << "Stanford data missing at " << ::sideslip::test::stanford_dir()        \
               << " (set -DSIDESLIP_STANFORD_DIR=...); required under CI=true";          \
      } else {                                                                           \
        GTEST_SKIP() << "Stanford data missing at " << ::sideslip::test::stanford_dir(); \
      }                                                                                  \
    }                                                                                    \
  } while (0)

// The Ferrari 250 LM with the authors' settings (as vehicles/ferrari_250lm.toml).
template <typename Scalar>
core::EstimatorConfig<Scalar> ferrari_config(core::PriorMode mode) {
  core::EstimatorConfig<Scalar> c;
  c.vehicle.mass_kg = Scalar(982);
  c.vehicle.yaw_inertia_kgm2 = Scalar(1605.4145166666665);
  c.vehicle.cog_to_front_axle_m = Scalar(1.33);
  c.vehicle.cog_to_rear_axle_m = Scalar(1.07);
  c.vehicle.cornering_stiffness_front_npr = Scalar(0.7e5);
  c.vehicle.cornering_stiffness_rear_npr = Scalar(1.2e5);
  c.vehicle.steering_ratio = Scalar(13.529);
  c.prior_mode = mode;
  return c;
}

// The same samples in float, for the float instantiations.
inline std::vector<core::Sample<float>> to_float(const std::vector<core::Sample<double>>& sd) {
  std::vector<core::Sample<float>> sf(sd.size());
  for (std::size_t k = 0; k < sd.size(); ++k) {
    sf[k].speed_mps = static_cast<float>(sd[k].speed_mps);
    sf[k].steering_angle_rad = static_cast<float>(sd[k].steering_angle_rad);
    sf[k].lateral_accel_mps2 = static_cast<float>(sd[k].lateral_accel_mps2);
    sf[k].yaw_rate_radps = static_cast<float>(sd[k].yaw_rate_radps);
  }
  return sf;
}

// A deterministic synthetic drive: speed and steering sweeps with
// measurements from the linear model plus pseudo-random noise.
inline std::vector<core::Sample<double>> synthetic_drive(std::size_t n, unsigned seed = 1) {
  std::vector<core::Sample<double>> s(n);
  const auto cfg = ferrari_config<double>(core::PriorMode::kMarginal);
  const auto c = core::ModelConstants<double>::make(cfg.vehicle, 0.01);
  unsigned state = seed;
  auto noise = [&state]() {  // LCG in [-1, 1)
    state = state * 1664525U + 1013904223U;
    return static_cast<double>(state >> 8U) / 8388608.0 - 1.0;
  };
  core::Vec2<double> x = core::zero_vec2<double>();
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 0.01 * static_cast<double>(k);
    s[k].speed_mps = 25.0 + 8.0 * std::sin(0.31 * t);
    s[k].steering_angle_rad = 0.03 * std::sin(1.7 * t) + 0.01 * std::sin(5.3 * t);
    const auto h = core::lateral_accel_row(c, s[k].speed_mps);
    s[k].lateral_accel_mps2 = h(0) * x(0) + h(1) * x(1) +
                              c.front_stiffness_over_mass * s[k].steering_angle_rad + 0.3 * noise();
    s[k].yaw_rate_radps = x(1) + 0.005 * noise();
    const auto tr = core::discrete_transition(c, s[k].speed_mps);
    x = core::mul(tr.f, x);
    x(0) += tr.g(0) * s[k].steering_angle_rad + 1e-3 * noise();
    x(1) += tr.g(1) * s[k].steering_angle_rad + 1e-3 * noise();
  }
  return s;
}

// Dense reference: stacks every whitened factor row into A, b (from the factor
// functions, not from the normal-equation assembly) and solves with Eigen LLT.
struct DenseProblem {
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> rhs;
  int states = 0;

  explicit DenseProblem(int n_states) : states(n_states) {}

  void add(int state_a, const Eigen::MatrixXd& ja, int state_b, const Eigen::MatrixXd& jb,
           const Eigen::VectorXd& e0) {
    for (int r = 0; r < e0.size(); ++r) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(2 * states);
      row.segment(2 * state_a, 2) += ja.row(r);
      if (state_b >= 0) row.segment(2 * state_b, 2) += jb.row(r);
      rows.push_back(row);
      rhs.push_back(-e0(r));
    }
  }

  Eigen::MatrixXd a() const {
    Eigen::MatrixXd m(static_cast<int>(rows.size()), 2 * states);
    for (std::size_t i = 0; i < rows.size(); ++i) m.row(static_cast<int>(i)) = rows[i];
    return m;
  }
  Eigen::VectorXd b() const {
    return Eigen::Map<const Eigen::VectorXd>(rhs.data(), static_cast<int>(rhs.size()));
  }
  Eigen::VectorXd solve() const {
    const Eigen::MatrixXd am = a();
    const Eigen::MatrixXd h = am.transpose() * am;
    return h.llt().solve(am.transpose() * b());
  }
  Eigen::MatrixXd covariance() const {
    const Eigen::MatrixXd am = a();
    const Eigen::MatrixXd h = am.transpose() * am;
    return h.inverse();
  }
};

// Adds the factors of a chain of samples: measurements on states 0..m-1,
// dynamics j -> j+1 for j < m-1, plus j = m-1 -> m when with_prediction.
inline void add_chain(DenseProblem* p, const core::EstimatorConfig<double>& cfg,
                      const core::Sample<double>* s, int m, bool with_prediction) {
  const auto c = core::ModelConstants<double>::make(cfg.vehicle, cfg.sample_period_s);
  const auto& n = cfg.noise;
  const core::Vec2<double> z = core::zero_vec2<double>();
  for (int j = 0; j < m; ++j) {
    double e0 = 0;
    core::RowVec2<double> jr;
    core::yaw_rate_factor(z, s[j].yaw_rate_radps, n.yaw_rate_meas_radps, &e0, &jr);
    p->add(j, jr, -1, Eigen::MatrixXd(), Eigen::VectorXd::Constant(1, e0));
    core::lateral_accel_factor(c, z, s[j].lateral_accel_mps2, s[j].speed_mps,
                               s[j].steering_angle_rad, n.lateral_accel_mps2, &e0, &jr);
    p->add(j, jr, -1, Eigen::MatrixXd(), Eigen::VectorXd::Constant(1, e0));
    if (j < m - 1 || with_prediction) {
      core::Vec2<double> e;
      core::Mat2<double> jp;
      core::Mat2<double> jn;
      core::dynamics_factor(c, z, z, s[j].speed_mps, s[j].steering_angle_rad, n.beta_dynamics_rad,
                            n.yaw_rate_dynamics_radps, &e, &jp, &jn);
      p->add(j, jp, j + 1, jn, e);
    }
  }
}

inline void add_prior(DenseProblem* p, int state, const core::Vec2<double>& mean, double sigma) {
  core::Vec2<double> e;
  core::Mat2<double> j;
  core::prior_factor(core::zero_vec2<double>(), mean, sigma, sigma, &e, &j);
  p->add(state, j, -1, Eigen::MatrixXd(), e);
}

}  // namespace sideslip::test
