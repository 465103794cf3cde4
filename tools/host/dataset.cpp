#include "host/dataset.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <fmt/std.h>

#include "host/output_file.hpp"

namespace sideslip::host {

namespace {
bool is_blank(const std::string& s) {
  return s.find_first_not_of(" \t\r") == std::string::npos;
}
}  // namespace

std::vector<double> read_column_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {  // it opens, then reads as "read error"
    throw InputError(fmt::format("{}:0: is a folder, not a column file", file.string()));
  }
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}:0: cannot open file", file.string()));
  std::vector<double> values;
  std::string line;
  std::size_t line_no = 0;
  std::size_t first_blank = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (is_blank(line)) {
      if (first_blank == 0) first_blank = line_no;
      continue;
    }
    if (first_blank != 0) {
      throw InputError(fmt::format("{}:{}: blank line inside the data (values continue at line {})",
                                   file.string(), first_blank, line_no));
    }
    const char* begin = line.c_str();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    // A NUL would end the C string early and hide what follows it; strtod also reads
    // hexadecimal ("0x15"), which no drive file writes.
    if (end == begin || line.find('\0') != std::string::npos ||
        line.find_first_of("xX") != std::string::npos || !is_blank(std::string(end))) {
      throw InputError(fmt::format("{}:{}: expected one number, got '{}'", file.string(), line_no,
                                   line.substr(0, line.find('\0')).substr(0, 60)));
    }
    // ERANGE also flags a subnormal (1e-310), which is a finite number: only overflow is refused.
    if (!std::isfinite(v) || (errno == ERANGE && std::fabs(v) > 1.0)) {
      throw InputError(fmt::format("{}:{}: value '{}' is not a finite number", file.string(),
                                   line_no, line.substr(0, 60)));
    }
    values.push_back(v);
  }
  if (in.bad()) throw InputError(fmt::format("{}:{}: read error", file.string(), line_no));
  if (values.empty()) throw InputError(fmt::format("{}:0: file holds no values", file.string()));
  return values;
}

namespace {
// The first sample whose step from the previous one is more than half a period off, or 0 (none).
std::size_t first_off_period_step(const std::vector<double>& t_s, double sample_period_s) {
  for (std::size_t k = 1; k < t_s.size(); ++k) {
    const double step = t_s[k] - t_s[k - 1];
    // Written as !(within) so that a NaN step is off-period too.
    if (!(std::fabs(step - sample_period_s) <= 0.5 * sample_period_s)) return k;
  }
  return 0;
}
}  // namespace

void check_sample_period(const Dataset& d, double sample_period_s,
                         const std::filesystem::path& dir) {
  const std::size_t k = first_off_period_step(d.t_s, sample_period_s);
  if (k == 0) return;
  throw InputError(fmt::format(
      "{}:{}: time step {:.9g} s from the previous sample, not the vehicle file's "
      "sample_period_s {:.9g} s (within half of it): the estimators step by that period",
      (dir / "t.txt").string(), k + 1, d.t_s[k] - d.t_s[k - 1], sample_period_s));
}

void check_time_steps(const std::vector<double>& t_s, double sample_period_s,
                      const std::string& label) {
  const std::size_t k = first_off_period_step(t_s, sample_period_s);
  if (k == 0) return;
  throw InputError(fmt::format(
      "{}[{}]: time step {:.9g} s from the previous sample, not the vehicle file's "
      "sample_period_s {:.9g} s (within half of it): the estimators step by that period",
      label, k, t_s[k] - t_s[k - 1], sample_period_s));
}

Dataset load_dataset(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(
        fmt::format("{}:0: not a folder (expected the Stanford layout: t.txt, vx.txt, "
                    "ayCG.txt, yawRate.txt, delta.txt)",
                    dir.string()));
  }
  Dataset d;
  d.t_s = read_column_file(dir / "t.txt");
  struct Column {
    const char* file;
    std::vector<double>* dest;
  };
  const Column required[] = {{"vx.txt", &d.speed_mps},
                             {"ayCG.txt", &d.lateral_accel_mps2},
                             {"yawRate.txt", &d.yaw_rate_radps},
                             {"delta.txt", &d.steering_angle_rad}};
  for (const Column& c : required) *c.dest = read_column_file(dir / c.file);
  if (std::filesystem::exists(dir / "beta_true.txt")) {
    d.beta_true_rad = read_column_file(dir / "beta_true.txt");
  }
  const std::size_t n = d.t_s.size();
  auto check = [&](const char* name, const std::vector<double>& v) {
    if (!v.empty() && v.size() != n) {
      throw InputError(
          fmt::format("{}:{}: has {} rows but t.txt has {} (files must align row by row)",
                      (dir / name).string(), std::min(v.size(), n) + 1, v.size(), n));
    }
  };
  for (const Column& c : required) check(c.file, *c.dest);
  check("beta_true.txt", d.beta_true_rad);
  for (std::size_t k = 1; k < n; ++k) {
    if (!(d.t_s[k] > d.t_s[k - 1])) {
      throw InputError(
          fmt::format("{}:{}: time does not increase", (dir / "t.txt").string(), k + 1));
    }
  }
  return d;
}

void write_dataset(const std::filesystem::path& dir, const Dataset& d) {
  std::filesystem::create_directories(dir);
  auto write = [&](const char* name, const std::vector<double>& v) {
    std::string text;
    text.reserve(v.size() * 17);
    for (double x : v) fmt::format_to(std::back_inserter(text), "{:.9e}\n", x);
    write_text_file(dir / name, text);  // the commands' one writer (output_file.hpp)
  };
  write("t.txt", d.t_s);
  write("vx.txt", d.speed_mps);
  write("ayCG.txt", d.lateral_accel_mps2);
  write("yawRate.txt", d.yaw_rate_radps);
  write("delta.txt", d.steering_angle_rad);
  if (d.has_beta_true()) write("beta_true.txt", d.beta_true_rad);
}

}  // namespace sideslip::host
