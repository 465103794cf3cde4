// Batch least squares over a whole log: the same block-tridiagonal LDL^T elimination
// streamed over all N samples through caller-provided storage (O(N) time and
// memory, no heap). Samples that cannot be fused (low speed) split the log
// into independent segments; each segment starts from the initial prior.
#pragma once

#include <cstddef>

#include "sideslip/core/block_tridiagonal.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

template <typename Scalar>
struct BatchResult {
  Status status{kStatusOk};      // union of the per-sample bits, plus failures
  std::size_t failed_sample{0};  // first sample of a failed segment (if any)
};

// Storage the caller provides: one cell per sample (the block LDL^T form of
// block_tridiagonal.hpp: 9 scalars).
template <typename Scalar>
using BatchCell = BlockLdltCell<Scalar>;

template <typename Scalar>
class BatchSmoother {
 public:
  Status configure(const EstimatorConfig<Scalar>& cfg) {
    check_ = validate(cfg);
    configured_ = check_.ok();
    if (!configured_) return kStatusInvalidConfig;
    cfg_ = cfg;
    model_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
    dyn_info_next_ = dynamics_info_next(cfg.noise);
    return kStatusOk;
  }

  ParamCheck check() const { return check_; }

  // Solves samples[0..n). cells must hold at least n cells. Writes estimates[k]
  // (beta_sigma_rad from the marginal covariance when want_sigma) and, when
  // sample_status is non-null, the status bits of each sample.
  BatchResult<Scalar> solve(const Sample<Scalar>* samples, std::size_t n, BatchCell<Scalar>* cells,
                            std::size_t cell_capacity, Estimate<Scalar>* estimates,
                            Status* sample_status, bool want_sigma = true) const {
    BatchResult<Scalar> res;
    if (!configured_) {
      res.status = kStatusInvalidConfig | kStatusNoEstimate;
      return res;
    }
    if (cell_capacity < n) {
      res.status = kStatusCapacityExceeded | kStatusNoEstimate;
      return res;
    }
    InputGate<Scalar> gate;
    std::size_t k = 0;
    while (k < n) {
      GatedSample<Scalar> gs = gate.gate(cfg_.limits, samples[k]);
      if (!gs.fuse) {
        write_kinematic(gs, &estimates[k]);
        if (sample_status != nullptr) sample_status[k] = gs.status;
        res.status |= gs.status;
        ++k;
        continue;
      }
      // A fused segment [begin, end): stream blocks through the cells.
      const std::size_t begin = k;
      SampleTerms<Scalar> prev_terms{};
      bool ok = true;
      InputGate<Scalar> lookahead = gate;
      while (true) {
        const SampleTerms<Scalar> t = sample_terms(model_, cfg_.noise, gs);
        if (sample_status != nullptr) sample_status[k] = gs.status;
        res.status |= gs.status;
        // Does the segment continue past k?
        GatedSample<Scalar> next{};
        bool has_next = false;
        if (k + 1 < n) {
          lookahead = gate;
          next = lookahead.gate(cfg_.limits, samples[k + 1]);
          has_next = next.fuse;
        }
        ok = forward_block(t, has_next, k == begin ? nullptr : &prev_terms, cells, k);
        if (!ok) break;
        prev_terms = t;
        if (!has_next) break;
        gate = lookahead;
        gs = next;
        ++k;
      }
      if (!ok) {
        // Report and leave the segment as no-estimate rather than garbage.
        res.status |= kStatusNotPositiveDefinite | kStatusNoEstimate;
        if (res.failed_sample == 0 && begin > 0) res.failed_sample = begin;
        // Skip to the end of this segment.
        while (k + 1 < n) {
          GatedSample<Scalar> nx = gate.gate(cfg_.limits, samples[k + 1]);
          if (!nx.fuse) break;
          ++k;
        }
        for (std::size_t j = begin; j <= k; ++j) {
          estimates[j] = Estimate<Scalar>{};
          if (sample_status != nullptr) sample_status[j] |= kStatusNoEstimate;
        }
        ++k;
        continue;
      }
      const std::size_t len = k - begin + 1;
      ldlt_back_substitute(cells + begin, len);
      for (std::size_t j = begin; j <= k; ++j) {
        estimates[j].state.beta_rad = cells[j].y0;
        estimates[j].state.yaw_rate_radps = cells[j].y1;
        estimates[j].beta_sigma_rad = Scalar(0);
      }
      if (want_sigma) sigmas(cells + begin, len, estimates + begin);
      ++k;
    }
    return res;
  }

  // Streaming form of solve(), for logs too long to hold their input: the forward pass pulls
  // sample k from next_sample() (any functor returning Sample<Scalar>, called exactly n
  // times, in order, k = 0 .. n-1), so per sample only cells[k] (the factor, 72 bytes in
  // double) and estimates[k] (24) are stored: 96 bytes against solve()'s 128 with its input
  // array. Back substitution and the covariance recursion run as one backward pass that
  // writes the estimates directly. Every estimate, the result, and the status of every
  // sample solve() defines are bit-identical to solve() (the same operations in the same
  // order; tests/core/test_batch_streaming.cpp). One difference, in the failure case only: the
  // samples of a segment that failed after the failing sample get their gate status plus
  // kStatusNoEstimate here, where solve() only ORs kStatusNoEstimate into sample_status.
  template <typename Source>
  BatchResult<Scalar> solve_streaming(Source&& next_sample, std::size_t n, BatchCell<Scalar>* cells,
                                      std::size_t cell_capacity, Estimate<Scalar>* estimates,
                                      Status* sample_status, bool want_sigma = true) const {
    BatchResult<Scalar> res;
    if (!configured_) {
      res.status = kStatusInvalidConfig | kStatusNoEstimate;
      return res;
    }
    if (cell_capacity < n) {
      res.status = kStatusCapacityExceeded | kStatusNoEstimate;
      return res;
    }
    // Each sample is pulled and gated exactly once; solve() gates sample k+1 ahead on a copy
    // of the gate and, when the segment ends there, gates it again from the same state, which
    // gives the same result, so carrying the look-ahead over is the same computation.
    InputGate<Scalar> gate;
    GatedSample<Scalar> gs{};
    if (n > 0) gs = gate.gate(cfg_.limits, next_sample());
    std::size_t k = 0;
    while (k < n) {
      if (!gs.fuse) {
        write_kinematic(gs, &estimates[k]);
        if (sample_status != nullptr) sample_status[k] = gs.status;
        res.status |= gs.status;
        if (++k < n) gs = gate.gate(cfg_.limits, next_sample());
        continue;
      }
      const std::size_t begin = k;
      SampleTerms<Scalar> prev_terms{};
      bool ok = true;
      GatedSample<Scalar> next{};  // sample k+1 gated, once pulled
      while (true) {
        const SampleTerms<Scalar> t = sample_terms(model_, cfg_.noise, gs);
        if (sample_status != nullptr) sample_status[k] = gs.status;
        res.status |= gs.status;
        bool has_next = false;
        if (k + 1 < n) {
          next = gate.gate(cfg_.limits, next_sample());
          has_next = next.fuse;
        }
        ok = forward_block(t, has_next, k == begin ? nullptr : &prev_terms, cells, k);
        if (!ok) break;
        prev_terms = t;
        if (!has_next) break;
        gs = next;
        ++k;
      }
      if (!ok) {
        res.status |= kStatusNotPositiveDefinite | kStatusNoEstimate;
        if (res.failed_sample == 0 && begin > 0) res.failed_sample = begin;
        for (std::size_t j = begin; j <= k; ++j) {
          estimates[j] = Estimate<Scalar>{};
          if (sample_status != nullptr) sample_status[j] |= kStatusNoEstimate;
        }
        // The rest of the segment: no estimate either (solve() leaves their gate bits out of
        // res.status, and so does this).
        while (k + 1 < n && next.fuse) {
          ++k;
          estimates[k] = Estimate<Scalar>{};
          if (sample_status != nullptr) sample_status[k] = next.status | kStatusNoEstimate;
          if (k + 1 < n) next = gate.gate(cfg_.limits, next_sample());
        }
        if (++k < n) gs = next;
        continue;
      }
      back_pass(cells + begin, k - begin + 1, estimates + begin, want_sigma);
      if (++k < n) gs = next;
    }
    return res;
  }

 private:
  // One block of the forward elimination, shared by solve() and solve_streaming(): sample k's
  // diagonal block and right-hand side (its measurements, the dynamics factor to k+1 when the
  // segment continues, and either the initial prior (prev == nullptr: k starts the segment) or
  // the dynamics factor from k-1), eliminated into cells[k].
  bool forward_block(const SampleTerms<Scalar>& t, bool has_next, const SampleTerms<Scalar>* prev,
                     BatchCell<Scalar>* cells, std::size_t k) const {
    Mat2<Scalar> d = t.meas_info;
    Vec2<Scalar> g = t.meas_rhs;
    if (has_next) {
      d = d + t.dyn_info_prev;
      g = g + t.dyn_rhs_prev;
    }
    if (prev == nullptr) {
      const Scalar w = Scalar(1) / (cfg_.noise.initial_prior * cfg_.noise.initial_prior);
      d(0, 0) += w;
      d(1, 1) += w;
      d(0, 1) = d(1, 0);
      return ldlt_forward_first(d, g, &cells[k]);
    }
    d = d + dyn_info_next_;
    g = g + prev->dyn_rhs_next;
    d(0, 1) = d(1, 0);
    return ldlt_forward_next(&cells[k - 1], d, prev->dyn_cross, g, &cells[k]);
  }

  // Back substitution (ldlt_back_substitute) and, when want_sigma, the covariance recursion
  // (sigmas) in one backward sweep over the cells: the same operations in the same order per
  // block, so the same bits, with one pass over the factor instead of two and x written to
  // the estimates instead of back into the cells.
  static void back_pass(const BatchCell<Scalar>* cells, std::size_t n, Estimate<Scalar>* est,
                        bool want_sigma) {
    const BatchCell<Scalar>& last = cells[n - 1];
    Scalar x0 = last.w00 * last.y0 + last.w10 * last.y1;
    Scalar x1 = last.w10 * last.y0 + last.w11 * last.y1;
    est[n - 1].state.beta_rad = x0;
    est[n - 1].state.yaw_rate_radps = x1;
    est[n - 1].beta_sigma_rad = Scalar(0);
    if (!want_sigma) {
      for (std::size_t k = n - 1; k > 0; --k) {
        const BatchCell<Scalar>& c = cells[k - 1];
        const Scalar n0 = (c.w00 * c.y0 + c.w10 * c.y1) - (c.k00 * x0 + c.k10 * x1);
        const Scalar n1 = (c.w10 * c.y0 + c.w11 * c.y1) - (c.k01 * x0 + c.k11 * x1);
        x0 = n0;
        x1 = n1;
        est[k - 1].state.beta_rad = x0;
        est[k - 1].state.yaw_rate_radps = x1;
        est[k - 1].beta_sigma_rad = Scalar(0);
      }
      return;
    }
    Mat2<Scalar> sigma = ldlt_last_covariance(last);
    est[n - 1].beta_sigma_rad = std::sqrt(sigma(0, 0));
    for (std::size_t k = n - 1; k > 0; --k) {
      const BatchCell<Scalar>& c = cells[k - 1];
      const Scalar n0 = (c.w00 * c.y0 + c.w10 * c.y1) - (c.k00 * x0 + c.k10 * x1);
      const Scalar n1 = (c.w10 * c.y0 + c.w11 * c.y1) - (c.k01 * x0 + c.k11 * x1);
      x0 = n0;
      x1 = n1;
      sigma = ldlt_covariance_step(c, sigma);
      est[k - 1].state.beta_rad = x0;
      est[k - 1].state.yaw_rate_radps = x1;
      est[k - 1].beta_sigma_rad = std::sqrt(sigma(0, 0));
    }
  }

  // Marginal variances by the backward recursion, streamed so that no extra
  // storage is needed (see ldlt_covariance_step).
  static void sigmas(const BatchCell<Scalar>* cells, std::size_t n, Estimate<Scalar>* est) {
    Mat2<Scalar> sigma = ldlt_last_covariance(cells[n - 1]);
    est[n - 1].beta_sigma_rad = std::sqrt(sigma(0, 0));
    for (std::size_t k = n - 1; k > 0; --k) {
      sigma = ldlt_covariance_step(cells[k - 1], sigma);
      est[k - 1].beta_sigma_rad = std::sqrt(sigma(0, 0));
    }
  }

  void write_kinematic(const GatedSample<Scalar>& gs, Estimate<Scalar>* e) const {
    *e = low_speed_estimate(model_, gs);
  }

  EstimatorConfig<Scalar> cfg_{};
  ModelConstants<Scalar> model_{};
  Mat2<Scalar> dyn_info_next_{};
  ParamCheck check_{};
  bool configured_{false};
};

}  // namespace sideslip::core
