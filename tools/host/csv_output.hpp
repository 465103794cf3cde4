// CSV output of an estimate run: t_s,beta_rad,yaw_rate_radps,beta_sigma_rad,status
// [,beta_true_rad]; one row per input sample; numbers in %.9e, status as a
// decimal bitfield (core/status.hpp). Deterministic: same rows, same bytes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "host/dataset.hpp"
#include "host/output_file.hpp"  // write_text_file, for every caller of this header
#include "host/run_estimators.hpp"

namespace sideslip::host {

std::string format_estimate_csv(const std::vector<double>& t_s,
                                const std::vector<EstimateRow>& rows,
                                const std::vector<double>& beta_true_rad);

}  // namespace sideslip::host
