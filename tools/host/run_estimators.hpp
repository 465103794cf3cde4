// Runs the core estimators over a whole log on the host and collects one row
// per input sample at a chosen lag.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/vehicle_file.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::host {

enum class EstimatorKind { kFixedLag, kKalman, kBatch };

struct RunOptions {
  EstimatorKind kind{EstimatorKind::kFixedLag};
  core::PriorMode prior_mode{core::PriorMode::kPaper};
  std::size_t window{5};           // fixed-lag window length M (1..20)
  std::optional<std::size_t> lag;  // default M - 1 (the window start)
  bool use_float{false};           // run the float instantiation (as on Cortex-M4F)
  // Fixed-lag only: when set, the 3-state [beta, r, b_ay] smoother with a
  // random-walk lateral-acceleration offset of this sigma per sample
  // (core/offset_smoother.hpp; always exact marginalisation).
  std::optional<double> offset_walk_mps2;
  double offset_initial_mps2{1.0};
};

constexpr std::size_t kMaxWindow = 20;

struct EstimateRow {
  double beta_rad{0};
  double yaw_rate_radps{0};
  double beta_sigma_rad{0};
  std::uint32_t status{0};
};

// Row k holds the estimate of sample k at lag min(lag, lags reached): rows at
// the end of the log that never reach the lag keep their latest estimate.
// Throws InputError for an invalid option (window, lag) or configuration.
std::vector<EstimateRow> run_estimator(const VehicleFile& vehicle,
                                       const std::vector<core::Sample<double>>& samples,
                                       const RunOptions& options);

std::string describe(const RunOptions& options);

}  // namespace sideslip::host
