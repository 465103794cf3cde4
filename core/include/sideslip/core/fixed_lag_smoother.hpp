// The paper's fixed-lag factor-graph smoother (§3) on x_k = [beta_k, r_k]: the model policy of
// the one fixed-lag window (fixed_lag_window.hpp) with the factors of bicycle_model.hpp
// (residuals 7a-7d), whose normal-equation terms normal_equations.hpp builds. Both of the
// paper's window priors: PriorMode::kPaper (the authors' sigma-100 prior on the window's first
// state) and kMarginal (the oldest state marginalised: lag 0 equals the batch solution).
#pragma once

#include <cstddef>

#include "sideslip/core/fixed_lag_window.hpp"
#include "sideslip/core/normal_equations.hpp"

namespace sideslip::core {

template <typename ScalarT>
struct BicycleWindowModel {
  using Scalar = ScalarT;
  static constexpr int kN = 2;
  static constexpr bool kPaperPrior = true;
  struct Settings {};
  static constexpr bool kRelinearise = false;  // linear: terms built once, kept
  using Kept = WindowTerms<Scalar, kN>;
  using Output = SmootherOutput<Scalar>;

  static ParamCheck validate(const Settings& /*settings*/) { return {}; }

  void configure(const EstimatorConfig<Scalar>& cfg, const Settings& /*settings*/) {
    constants_ = ModelConstants<Scalar>::make(cfg.vehicle, cfg.sample_period_s);
  }

  const ModelConstants<Scalar>& constants() const { return constants_; }

  WindowTerms<Scalar, 2> terms(const EstimatorConfig<Scalar>& cfg,
                               const GatedSample<Scalar>& gs) const {
    const SampleTerms<Scalar> t = sample_terms(constants_, cfg.noise, gs);
    WindowTerms<Scalar, 2> w;
    w.own[0] = t.meas_info(0, 0) + t.dyn_info_prev(0, 0);
    w.own[1] = t.meas_info(1, 0) + t.dyn_info_prev(1, 0);
    w.own[2] = t.meas_info(1, 1) + t.dyn_info_prev(1, 1);
    w.own_rhs[0] = t.meas_rhs(0) + t.dyn_rhs_prev(0);
    w.own_rhs[1] = t.meas_rhs(1) + t.dyn_rhs_prev(1);
    w.cross[0][0] = t.dyn_cross(0, 0);
    w.cross[0][1] = t.dyn_cross(0, 1);
    w.cross[1][0] = t.dyn_cross(1, 0);
    w.cross[1][1] = t.dyn_cross(1, 1);
    w.next_rhs[0] = t.dyn_rhs_next(0);
    w.next_rhs[1] = t.dyn_rhs_next(1);
    return w;
  }

  Mat2<Scalar> dynamics_info_next(const EstimatorConfig<Scalar>& cfg) const {
    return core::dynamics_info_next(cfg.noise);
  }

  Scalar initial_information(const EstimatorConfig<Scalar>& cfg, int /*state*/) const {
    return Scalar(1) / (cfg.noise.initial_prior * cfg.noise.initial_prior);
  }

 private:
  ModelConstants<Scalar> constants_{};
};

// Window of WindowLength samples (the capacity; configure() may choose a shorter one).
template <typename Scalar, std::size_t WindowLength = 5>
using FixedLagSmoother = FixedLagWindow<BicycleWindowModel<Scalar>, WindowLength>;

}  // namespace sideslip::core
