#include "host/metrics.hpp"

#include <cmath>

#include <fmt/format.h>

namespace sideslip::host {

namespace {
constexpr double kRadToDeg = 57.295779513082320876798;
}

std::vector<Span> evaluation_spans(std::size_t n) {
  return {{"first_half", 0, n / 2}, {"second_half", n / 2, n}, {"whole", 0, n}};
}

double rms_error(const std::vector<double>& a, const std::vector<double>& b, std::size_t begin,
                 std::size_t end) {
  double sum = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    const double d = a[k] - b[k];
    sum += d * d;
  }
  return end > begin ? std::sqrt(sum / static_cast<double>(end - begin)) : 0.0;
}

Scores score(const std::string& name, const std::vector<EstimateRow>& rows,
             const std::vector<double>& beta_true_rad, const std::vector<double>& yaw_rate_radps) {
  std::vector<double> beta(rows.size());
  std::vector<double> yaw(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    beta[k] = rows[k].beta_rad;
    yaw[k] = rows[k].yaw_rate_radps;
  }
  Scores s;
  s.estimator = name;
  for (const Span& sp : evaluation_spans(rows.size())) {
    s.beta_rmse_deg.push_back(
        beta_true_rad.empty() ? 0.0 : kRadToDeg * rms_error(beta, beta_true_rad, sp.begin, sp.end));
    s.yaw_rate_rmse_dps.push_back(kRadToDeg * rms_error(yaw, yaw_rate_radps, sp.begin, sp.end));
    s.span_samples.push_back(sp.end - sp.begin);
  }
  return s;
}

std::string table_figure(double value, std::size_t span_samples) {
  return span_samples > 0 ? fmt::format("{:.4f}", value) : "n/a";
}

std::string json_figure(double value, std::size_t span_samples) {
  return span_samples > 0 ? fmt::format("{:.10g}", value) : "null";
}

}  // namespace sideslip::host
