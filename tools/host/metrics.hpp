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
  std::vector<std::size_t> span_samples;  // samples in each span (0: no figure, not an RMSE of 0)
};

// A span's figure as the tables print it ("%.4f"), or "n/a" where the span had no sample (a
// one-row drive's first half): an RMSE of 0 there would read as a perfect score.
std::string table_figure(double value, std::size_t span_samples);
// The same for the JSON ("%.10g"), or null (JSON has no NaN).
std::string json_figure(double value, std::size_t span_samples);

Scores score(const std::string& name, const std::vector<EstimateRow>& rows,
             const std::vector<double>& beta_true_rad, const std::vector<double>& yaw_rate_radps);

}  // namespace sideslip::host
