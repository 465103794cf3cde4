#include "host/csv_output.hpp"

#include <fmt/format.h>

namespace sideslip::host {

std::string format_estimate_csv(const std::vector<double>& t_s,
                                const std::vector<EstimateRow>& rows,
                                const std::vector<double>& beta_true_rad) {
  const bool truth = !beta_true_rad.empty();
  std::string out = "t_s,beta_rad,yaw_rate_radps,beta_sigma_rad,status";
  out += truth ? ",beta_true_rad\n" : "\n";
  out.reserve(out.size() + rows.size() * (truth ? 84 : 68));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const EstimateRow& r = rows[k];
    fmt::format_to(std::back_inserter(out), "{:.6f},{:.9e},{:.9e},{:.9e},{}", t_s[k], r.beta_rad,
                   r.yaw_rate_radps, r.beta_sigma_rad, r.status);
    if (truth) fmt::format_to(std::back_inserter(out), ",{:.9e}", beta_true_rad[k]);
    out += '\n';
  }
  return out;
}

}  // namespace sideslip::host
