// Reference checks shared by the synthetic and the Stanford tests.
#pragma once

#include <gtest/gtest.h>

#include "sideslip/core/sideslip.hpp"
#include "test_support.hpp"

namespace sideslip::test {

inline std::vector<core::Estimate<double>> batch_solve(const core::EstimatorConfig<double>& cfg,
                                                       const std::vector<core::Sample<double>>& s,
                                                       std::size_t n) {
  using namespace sideslip::core;  // NOLINT(google-build-using-namespace)
  BatchSmoother<double> b;
  EXPECT_EQ(b.configure(cfg), kStatusOk);
  std::vector<BatchCell<double>> cells(n);
  std::vector<Estimate<double>> est(n);
  const BatchResult<double> r = b.solve(s.data(), n, cells.data(), n, est.data(), nullptr);
  EXPECT_TRUE(is_valid(r.status));
  return est;
}

// Exactness of the marginal mode: lag 0 at step k is the batch solution of
// samples 0..k at k, and lag M-1 is that batch solution at k-M+1.
inline void check_marginal_exact(const std::vector<core::Sample<double>>& s, std::size_t steps) {
  using namespace sideslip::core;  // NOLINT(google-build-using-namespace)
  const auto cfg = ferrari_config<double>(PriorMode::kMarginal);
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  ASSERT_EQ(fl.configure(cfg), kStatusOk);
  for (std::size_t k = 0; k < steps; ++k) {
    const SmootherOutput<double> out = fl.step(s[k]);
    ASSERT_TRUE(is_valid(out.status));
    const auto ref = batch_solve(cfg, s, k + 1);
    EXPECT_NEAR(out.newest.state.beta_rad, ref[k].state.beta_rad, 1e-9) << k;
    EXPECT_NEAR(out.newest.state.yaw_rate_radps, ref[k].state.yaw_rate_radps, 1e-9) << k;
    EXPECT_NEAR(out.newest.beta_sigma_rad, ref[k].beta_sigma_rad,
                1e-9 * std::max(1.0, ref[k].beta_sigma_rad))
        << k;
    const std::size_t start = k + 1 >= 5 ? k - 4 : 0;
    EXPECT_NEAR(out.window_start.state.beta_rad, ref[start].state.beta_rad, 1e-9) << k;
    EXPECT_NEAR(out.window_start.state.yaw_rate_radps, ref[start].state.yaw_rate_radps, 1e-9) << k;
  }
}

// Paper mode: each window is the authors' least-squares problem; compares the
// whole window with a dense solve of it built from the factor functions.
inline void check_paper_windows_against_dense(const std::vector<core::Sample<double>>& s) {
  using namespace sideslip::core;  // NOLINT(google-build-using-namespace)
  const auto cfg = ferrari_config<double>(PriorMode::kPaper);
  FixedLagSmootherWithoutMonitor<double, 5> fl;
  ASSERT_EQ(fl.configure(cfg), kStatusOk);
  Vec2<double> prev_s1 = zero_vec2<double>();
  for (std::size_t n = 0; n < s.size(); ++n) {
    const auto out = fl.step(s[n]);
    const std::size_t m = out.window_samples;
    ASSERT_EQ(m, std::min<std::size_t>(n + 1, 5));
    const std::size_t i = n + 1 - m;
    DenseProblem p(static_cast<int>(m) + 1);
    if (i == 0) {
      add_prior(&p, 0, zero_vec2<double>(), cfg.noise.initial_prior);
      add_prior(&p, 0, zero_vec2<double>(), cfg.noise.window_prior);
    } else {
      add_prior(&p, 0, prev_s1, cfg.noise.window_prior);
    }
    add_chain(&p, cfg, s.data() + i, static_cast<int>(m), true);
    const Eigen::VectorXd x = p.solve();
    for (std::size_t lag = 0; lag < m; ++lag) {
      Estimate<double> e;
      ASSERT_TRUE(fl.estimate_at_lag(lag, &e));
      const int b = static_cast<int>(m - 1 - lag);
      EXPECT_NEAR(e.state.beta_rad, x(2 * b), 1e-10) << "n=" << n << " lag=" << lag;
      EXPECT_NEAR(e.state.yaw_rate_radps, x(2 * b + 1), 1e-10) << "n=" << n << " lag=" << lag;
    }
    EXPECT_NEAR(out.predicted.state.beta_rad, x(2 * static_cast<int>(m)), 1e-10);
    // The next window's prior is centred on this window's state 1 (if full).
    if (m == 5) {
      Estimate<double> e1;
      ASSERT_TRUE(fl.estimate_at_lag(m - 2, &e1));
      prev_s1 = Vec2<double>(e1.state.beta_rad, e1.state.yaw_rate_radps);
    }
  }
}

}  // namespace sideslip::test
