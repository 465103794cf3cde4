// Batch least squares over a whole log: the same block-tridiagonal LDL^T elimination
// streamed over all N samples through caller-provided storage (O(N) time and
// memory, no heap). Samples that cannot be fused (low speed) split the log
// into independent segments; each segment starts from the initial prior.
#pragma once

#include <cstddef>

#include "sideslip/core/block_ldlt.hpp"
#include "sideslip/core/consistency_monitor.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

template <typename Scalar>
struct BatchResult {
  Status status{kStatusOk};      // union of the per-sample bits, plus failures
  std::size_t failed_sample{0};  // first sample of a failed segment (if any)
};

// Storage the caller provides: one cell per sample (the 2x2 block LDL^T cell of
// block_ldlt.hpp: 9 scalars).
template <typename Scalar>
using BatchCell = LdltCell<Scalar, 2>;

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
  // sample_status is non-null, the status bits of each sample. The array form of
  // solve_streaming(): one loop, the same results and the same failure behaviour.
  BatchResult<Scalar> solve(const Sample<Scalar>* samples, std::size_t n, BatchCell<Scalar>* cells,
                            std::size_t cell_capacity, Estimate<Scalar>* estimates,
                            Status* sample_status, bool want_sigma = true) const {
    std::size_t next = 0;
    return solve_streaming([samples, &next]() { return samples[next++]; }, n, cells, cell_capacity,
                           estimates, sample_status, want_sigma);
  }

  // The batch solve for logs too long to hold their input: the forward pass pulls sample k
  // from next_sample() (any functor returning Sample<Scalar>, called exactly n times, in
  // order, k = 0 .. n-1), so per sample only cells[k] (the factor, 72 bytes in double) and
  // estimates[k] (24) are stored: 96 bytes against solve()'s 128 with its input array. Back
  // substitution and the covariance recursion run as one backward pass that writes the
  // estimates directly. A segment that fails (non-positive pivot) gets no estimate: every
  // sample of it reports its gate status plus kStatusNoEstimate.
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

  // The consistency monitor over a solved drive (consistency_monitor.hpp), as the Kalman filter
  // and the saturating smoother carry it. Per fused sample: the post-fit whitened yaw-rate and
  // a_y residuals at the smoothed estimate (smaller than innovations, so the NIS test is the
  // conservative one here) and the rear-slip and beta-drift gates on the estimate. Every
  // monitored sample's estimates[k].beta_sigma_rad gets the model band; a mismatch also sets
  // kStatusModelMismatch in sample_status[k] and widens it further; beta is never touched. The
  // samples are pulled again, in order, n times (solve()'s array, or a second pass of a
  // streaming source); samples without an estimate restart the window. Returns kStatusOk (also
  // with mc.enabled false: nothing to do), or kStatusInvalidConfig when unconfigured, mc fails
  // validate() (which names the field) or sample_status is null; then nothing is touched.
  template <typename Source>
  Status monitor(Source&& next_sample, std::size_t n, const ConsistencyMonitorConfig<Scalar>& mc,
                 Estimate<Scalar>* estimates, Status* sample_status) const {
    if (!configured_ || !validate(mc).ok() || sample_status == nullptr) {
      return kStatusInvalidConfig;
    }
    if (!mc.enabled) return kStatusOk;
    InputGate<Scalar> gate;
    ConsistencyMonitor<Scalar> mon;
    for (std::size_t k = 0; k < n; ++k) {
      const GatedSample<Scalar> gs = gate.gate(cfg_.limits, next_sample());
      if (!gs.fuse || (sample_status[k] & kStatusNoEstimate) != 0U) {
        mon.reset();
        continue;
      }
      const Estimate<Scalar>& e = estimates[k];
      Vec2<Scalar> x;
      x(0) = e.state.beta_rad;
      x(1) = e.state.yaw_rate_radps;
      Scalar nis = Scalar(0);
      int dof = 0;
      if (gs.use_yaw_rate) {
        Scalar r = Scalar(0);
        yaw_rate_factor(x, gs.sample.yaw_rate_radps, cfg_.noise.yaw_rate_meas_radps, &r,
                        static_cast<RowVec2<Scalar>*>(nullptr));
        nis += r * r;
        ++dof;
      }
      if (gs.use_lateral_accel) {
        Scalar r = Scalar(0);
        lateral_accel_factor(model_, x, gs.sample.lateral_accel_mps2, gs.sample.speed_mps,
                             gs.sample.steering_angle_rad, cfg_.noise.lateral_accel_mps2, &r,
                             static_cast<RowVec2<Scalar>*>(nullptr));
        nis += r * r;
        ++dof;
      }
      const MonitorInput<Scalar> in = monitor_input(gs, x(0), x(1), nis, dof);
      const MonitorVerdict<Scalar> v =
          mon.step(mc, in, cfg_.sample_period_s, cfg_.vehicle.cog_to_rear_axle_m);
      if (v.mismatch) sample_status[k] |= kStatusModelMismatch;
      estimates[k].beta_sigma_rad = monitored_sigma(e.beta_sigma_rad, v);
    }
    return kStatusOk;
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

  // Back substitution and, when want_sigma, the covariance recursion in one backward sweep
  // over the cells (block_ldlt.hpp), x written to the estimates instead of back into the cells.
  static void back_pass(const BatchCell<Scalar>* cells, std::size_t n, Estimate<Scalar>* est,
                        bool want_sigma) {
    Scalar x[2];
    ldlt_last_value(cells[n - 1], x);
    Mat2<Scalar> sigma = ldlt_last_covariance(cells[n - 1]);
    for (std::size_t k = n; k-- > 0;) {
      if (k + 1 < n) {
        Scalar xn[2] = {x[0], x[1]};
        ldlt_back_value(cells[k], xn, x);
        if (want_sigma) sigma = ldlt_covariance_step(cells[k], sigma);
      }
      est[k].state.beta_rad = x[0];
      est[k].state.yaw_rate_radps = x[1];
      est[k].beta_sigma_rad = want_sigma ? std::sqrt(sigma(0, 0)) : Scalar(0);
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
