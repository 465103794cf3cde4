// BatchSmoother::solve_streaming against BatchSmoother::solve: bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include "sideslip/core/batch_smoother.hpp"

namespace sideslip::test {

template <typename Scalar>
bool same_bits(Scalar a, Scalar b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Runs both entry points over s (the streaming one pulling from a functor that counts its
// calls) and expects identical estimates, per-sample status and result. Returns the number
// of fused samples with a non-zero sigma (so a caller can check the case was not trivial).
template <typename Scalar>
std::size_t expect_streaming_bit_identical(const core::EstimatorConfig<Scalar>& cfg,
                                           const std::vector<core::Sample<Scalar>>& s,
                                           bool want_sigma) {
  core::BatchSmoother<Scalar> b;
  EXPECT_EQ(b.configure(cfg), core::kStatusOk);
  const std::size_t n = s.size();
  std::vector<core::BatchCell<Scalar>> cells_a(n);
  std::vector<core::BatchCell<Scalar>> cells_b(n);
  std::vector<core::Estimate<Scalar>> est_a(n);
  std::vector<core::Estimate<Scalar>> est_b(n);
  // Poisoned outputs: every slot must be written.
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  for (auto& e : est_b) e = core::Estimate<Scalar>{{nan, nan}, nan};
  std::vector<core::Status> st_a(n, 0);
  std::vector<core::Status> st_b(n, 0xFFFFU);
  const auto ra = b.solve(s.data(), n, cells_a.data(), n, est_a.data(), st_a.data(), want_sigma);
  std::size_t pulls = 0;
  const auto rb = b.solve_streaming(
      [&]() {
        EXPECT_LT(pulls, n);
        return s[pulls++];
      },
      n, cells_b.data(), n, est_b.data(), st_b.data(), want_sigma);
  EXPECT_EQ(pulls, n);
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_EQ(ra.failed_sample, rb.failed_sample);
  std::size_t with_sigma = 0;
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_TRUE(same_bits(est_a[k].state.beta_rad, est_b[k].state.beta_rad)) << k;
    EXPECT_TRUE(same_bits(est_a[k].state.yaw_rate_radps, est_b[k].state.yaw_rate_radps)) << k;
    EXPECT_TRUE(same_bits(est_a[k].beta_sigma_rad, est_b[k].beta_sigma_rad)) << k;
    EXPECT_EQ(st_a[k], st_b[k]) << k;
    if (est_b[k].beta_sigma_rad > Scalar(0)) ++with_sigma;
  }
  return with_sigma;
}

}  // namespace sideslip::test
