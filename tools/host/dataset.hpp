// Reader for a drive in the Stanford text layout: one value per line, one file
// per signal, aligned row by row (see ../shared/datasets/stanford-250lm/README.md).
//   t.txt        time, s
//   vx.txt       longitudinal speed at the CoG u, m/s
//   ayCG.txt     lateral acceleration at the CoG, m/s^2
//   yawRate.txt  yaw rate, rad/s
//   delta.txt    road-wheel steering angle, rad
//   beta_true.txt (optional) measured sideslip, rad
// Grammar of each file: lines of one decimal/scientific number with optional
// surrounding blanks; blank lines only at the end; no NaN or infinity.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "host/errors.hpp"
#include "sideslip/core/types.hpp"

namespace sideslip::host {

struct Dataset {
  std::vector<double> t_s;
  std::vector<double> speed_mps;
  std::vector<double> lateral_accel_mps2;
  std::vector<double> yaw_rate_radps;
  std::vector<double> steering_angle_rad;
  std::vector<double> beta_true_rad;  // empty when the folder has no beta_true.txt

  std::size_t size() const { return t_s.size(); }
  bool has_beta_true() const { return !beta_true_rad.empty(); }

  template <typename Scalar>
  std::vector<core::Sample<Scalar>> samples() const {
    std::vector<core::Sample<Scalar>> out(size());
    for (std::size_t k = 0; k < size(); ++k) {
      out[k].speed_mps = static_cast<Scalar>(speed_mps[k]);
      out[k].steering_angle_rad = static_cast<Scalar>(steering_angle_rad[k]);
      out[k].lateral_accel_mps2 = static_cast<Scalar>(lateral_accel_mps2[k]);
      out[k].yaw_rate_radps = static_cast<Scalar>(yaw_rate_radps[k]);
    }
    return out;
  }
};

// Reads one column file; throws InputError("FILE:LINE: ...") on a bad line.
std::vector<double> read_column_file(const std::filesystem::path& file);

// Refuses (InputError naming DIR/t.txt and the line) a drive whose time step is more than half a
// period away from the vehicle file's sample_period_s anywhere: every estimator steps by that
// period, so a gap (a 10-s jump) or another rate would be read as contiguous samples.
void check_sample_period(const Dataset& d, double sample_period_s,
                         const std::filesystem::path& dir);
// The same check on times that came from no file (the Python API's arrays): names LABEL[k],
// the 0-based index of the sample whose step is off.
void check_time_steps(const std::vector<double>& t_s, double sample_period_s,
                      const std::string& label);

// Reads a folder in the Stanford layout; throws InputError on a missing file,
// a bad line or unequal row counts (naming both files).
Dataset load_dataset(const std::filesystem::path& dir);

// Writes a dataset in the same layout (used by the simulator and tests).
void write_dataset(const std::filesystem::path& dir, const Dataset& d);

}  // namespace sideslip::host
