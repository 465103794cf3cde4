// sideslip tune: factor-noise sigmas by minimising the beta RMSE of the
// `marginal` fixed-lag smoother at one lag on the FIRST rows of a drive with
// beta_true (the tuning protocol). The rows after the fit range are cut off
// before anything runs, so they cannot influence the result.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct TuneArgs {
  std::string dataset;
  std::string vehicle;
  std::string output;
  std::size_t window = 5;
  std::size_t lag = 0;
  std::optional<std::size_t> fit_rows;
};

void run(const TuneArgs& a) {
  host::VehicleFile v = host::load_vehicle_file(a.vehicle);
  host::Dataset d = host::load_dataset(a.dataset);
  if (!d.has_beta_true()) {
    throw host::InputError(fmt::format("{}/beta_true.txt:0: tune needs the reference", a.dataset));
  }
  const std::size_t rows = a.fit_rows.value_or(d.size() / 2);
  if (rows < 100 || rows > d.size()) {
    throw host::InputError(fmt::format("option --fit-rows: {} is outside 100..{}", rows, d.size()));
  }
  for (auto* col : {&d.t_s, &d.speed_mps, &d.lateral_accel_mps2, &d.yaw_rate_radps,
                    &d.steering_angle_rad, &d.beta_true_rad}) {
    col->resize(rows);
  }
  const auto samples = d.samples<double>();
  host::RunOptions opt;
  opt.prior_mode = core::PriorMode::kMarginal;
  opt.window = a.window;
  opt.lag = a.lag;
  auto cost = [&](const host::VehicleFile& cand) {
    const auto est = host::run_estimator(cand, samples, opt);
    std::vector<double> beta(est.size());
    for (std::size_t k = 0; k < est.size(); ++k) beta[k] = est[k].beta_rad;
    return 57.29577951308232 * host::rms_error(beta, d.beta_true_rad, 0, rows);
  };
  double best = cost(v);
  std::printf("tune: fitting on rows [0, %zu) only; marginal M=%zu lag=%zu; start %.4f deg\n", rows,
              a.window, a.lag, best);
  // Coordinate search in log sigma: factors 2, then sqrt(2), then 2^(1/4).
  double* sig[] = {&v.estimator.noise.beta_dynamics_rad, &v.estimator.noise.yaw_rate_dynamics_radps,
                   &v.estimator.noise.yaw_rate_meas_radps, &v.estimator.noise.lateral_accel_mps2};
  const char* names[] = {"beta_dynamics_rad", "yaw_rate_dynamics_radps", "yaw_rate_meas_radps",
                         "lateral_accel_mps2"};
  int evals = 1;
  for (double f : {2.0, std::sqrt(2.0), std::pow(2.0, 0.25)}) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (std::size_t i = 0; i < 4; ++i) {
        for (double m : {f, 1.0 / f}) {
          host::VehicleFile cand = v;
          double* s = &cand.estimator.noise.beta_dynamics_rad;
          if (i == 1) s = &cand.estimator.noise.yaw_rate_dynamics_radps;
          if (i == 2) s = &cand.estimator.noise.yaw_rate_meas_radps;
          if (i == 3) s = &cand.estimator.noise.lateral_accel_mps2;
          *s *= m;
          const double c = cost(cand);
          ++evals;
          if (c < best - 1e-6) {
            best = c;
            *sig[i] = *s;
            improved = true;
          }
        }
      }
    }
  }
  std::printf("  %d evaluations, first-half RMSE %.4f deg:", evals, best);
  for (std::size_t i = 0; i < 4; ++i) std::printf(" %s %.4g", names[i], *sig[i]);
  std::printf("\n");
  v.name += fmt::format(" (noise tuned, marginal lag {})", a.lag);
  host::write_text_file(a.output, host::to_toml(v));
  std::printf("  -> %s\n", a.output.c_str());
}
}  // namespace

void register_tune_command(CLI::App& app) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Factor-noise sigmas minimising the first-half beta RMSE (needs beta_true)");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file (start values)")->required();
  cmd->add_option("--output", args->output, "vehicle TOML file to write")->required();
  cmd->add_option("--window", args->window, "fixed-lag window length M (1..20)");
  cmd->add_option("--lag", args->lag, "lag whose RMSE is minimised (default 0)");
  cmd->add_option("--fit-rows", args->fit_rows, "fit on rows [0, N) (default: first half, n/2)");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
