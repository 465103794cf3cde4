// Error metrics over the halves of a log (the tuning protocol: fit on the
// first half, score on the held-out second half).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "host/run_estimators.hpp"

namespace sideslip::host {

struct Span {
  const char* name;
  std::size_t begin;
  std::size_t end;  // exclusive
};

// first half [0, n/2), held-out second half [n/2, n), whole lap [0, n).
std::vector<Span> evaluation_spans(std::size_t n);

double rms_error(const std::vector<double>& a, const std::vector<double>& b, std::size_t begin,
                 std::size_t end);

struct Scores {
  std::string estimator;
  std::vector<double> beta_rmse_deg;      // one per span
  std::vector<double> yaw_rate_rmse_dps;  // vs the measured yaw rate, one per span
};

Scores score(const std::string& name, const std::vector<EstimateRow>& rows,
             const std::vector<double>& beta_true_rad, const std::vector<double>& yaw_rate_radps);

}  // namespace sideslip::host
