// The obvious alternative to BatchSmoother: assemble the same block-tridiagonal
// normal equations H x = g of all N samples (from sample_terms, exactly as the
// batch does) as Eigen triplets and solve them with Eigen::SimplicialLDLT
// (default AMD ordering; only the lower triangle is assembled because that is
// all SimplicialLDLT reads by default).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "sideslip/core/sideslip.hpp"

namespace sideslip::bench {

struct SparseSystem {
  Eigen::SparseMatrix<double> h;
  Eigen::VectorXd g;
  bool ok{false};  // false if a sample could not be fused (the batch would split there)
};

// Assembly of H (lower triangle) and g for samples[0..n), one fused segment.
inline void assemble_sparse(const core::EstimatorConfig<double>& cfg,
                            const core::Sample<double>* samples, std::size_t n,
                            std::vector<Eigen::Triplet<double>>* triplets, SparseSystem* sys) {
  using T = Eigen::Triplet<double>;
  const auto model = core::ModelConstants<double>::make(cfg.vehicle, cfg.sample_period_s);
  const core::Mat2<double> dyn_next = core::dynamics_info_next(cfg.noise);
  const double w0 = 1.0 / (cfg.noise.initial_prior * cfg.noise.initial_prior);
  const auto dim = static_cast<Eigen::Index>(2 * n);
  triplets->clear();
  triplets->reserve(7 * n);
  sys->g = Eigen::VectorXd::Zero(dim);
  sys->ok = true;
  core::InputGate<double> gate;
  core::SampleTerms<double> prev{};
  for (std::size_t k = 0; k < n; ++k) {
    const core::GatedSample<double> gs = gate.gate(cfg.limits, samples[k]);
    if (!gs.fuse) sys->ok = false;
    const core::SampleTerms<double> t = core::sample_terms(model, cfg.noise, gs);
    core::Mat2<double> d = t.meas_info;
    core::Vec2<double> g = t.meas_rhs;
    if (k + 1 < n) {
      d = d + t.dyn_info_prev;
      g = g + t.dyn_rhs_prev;
    }
    if (k == 0) {
      d(0, 0) += w0;
      d(1, 1) += w0;
    } else {
      d = d + dyn_next;
      g = g + prev.dyn_rhs_next;
    }
    // Eigen's default triplet index is int: 2 N < 2^31 for every N benchmarked.
    const int i = static_cast<int>(2 * k);
    triplets->push_back(T(i, i, d(0, 0)));
    triplets->push_back(T(i + 1, i, d(1, 0)));
    triplets->push_back(T(i + 1, i + 1, d(1, 1)));
    if (k > 0) {
      // Block (k, k-1) = dyn_cross of sample k-1, all four entries below the diagonal.
      const core::Mat2<double>& s = prev.dyn_cross;
      triplets->push_back(T(i, i - 2, s(0, 0)));
      triplets->push_back(T(i, i - 1, s(0, 1)));
      triplets->push_back(T(i + 1, i - 2, s(1, 0)));
      triplets->push_back(T(i + 1, i - 1, s(1, 1)));
    }
    sys->g(i) = g(0);
    sys->g(i + 1) = g(1);
    prev = t;
  }
  sys->h.resize(dim, dim);
  sys->h.setFromTriplets(triplets->begin(), triplets->end());
}

}  // namespace sideslip::bench
