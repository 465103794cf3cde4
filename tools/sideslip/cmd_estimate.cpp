// sideslip estimate: run one estimator over a drive and write CSV.
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct EstimateArgs {
  std::string dataset;
  std::string vehicle;
  std::string estimator = "fgls";
  std::size_t window = 5;
  std::string prior_mode = "paper";
  std::optional<std::size_t> lag;
  bool use_float = false;
  std::optional<double> offset_walk;
  std::string output;
  NoiseOverrides noise;
};

void run(const EstimateArgs& a) {
  host::VehicleFile vehicle = host::load_vehicle_file(a.vehicle);
  apply_noise_overrides(a.noise, &vehicle);
  const host::Dataset data = host::load_dataset(a.dataset);
  host::RunOptions opt;
  opt.kind = a.estimator == "kf"      ? host::EstimatorKind::kKalman
             : a.estimator == "batch" ? host::EstimatorKind::kBatch
                                      : host::EstimatorKind::kFixedLag;
  opt.prior_mode =
      a.prior_mode == "marginal" ? core::PriorMode::kMarginal : core::PriorMode::kPaper;
  opt.window = a.window;
  opt.lag = a.lag;
  opt.use_float = a.use_float;
  opt.offset_walk_mps2 = a.offset_walk;
  const auto rows = host::run_estimator(vehicle, data.samples<double>(), opt);
  host::write_text_file(a.output, host::format_estimate_csv(data.t_s, rows, data.beta_true_rad));
  std::printf("%s: %zu samples -> %s\n", host::describe(opt).c_str(), rows.size(),
              a.output.c_str());
  if (data.has_beta_true()) {
    const host::Scores s =
        host::score(host::describe(opt), rows, data.beta_true_rad, data.yaw_rate_radps);
    std::printf("beta RMSE (deg): first half %.4f, second half %.4f, whole %.4f\n",
                s.beta_rmse_deg[0], s.beta_rmse_deg[1], s.beta_rmse_deg[2]);
  }
}
}  // namespace

void register_estimate_command(CLI::App& app) {
  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = app.add_subcommand("estimate", "Run one estimator over a drive, write CSV");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file")->required();
  cmd->add_option("--estimator", args->estimator, "fgls | kf | batch")
      ->check(CLI::IsMember({"fgls", "kf", "batch"}));
  cmd->add_option("--window", args->window, "fixed-lag window length M (1..20)");
  cmd->add_option("--prior-mode", args->prior_mode, "paper | marginal")
      ->check(CLI::IsMember({"paper", "marginal"}));
  cmd->add_option("--lag", args->lag, "report each sample at this lag (default M-1)");
  cmd->add_flag("--float", args->use_float, "run the float build of the estimator");
  cmd->add_option("--ay-offset-walk", args->offset_walk,
                  "fgls: 3-state smoother with a random-walk a_y offset of this sigma per sample "
                  "(m/s^2; exact marginalisation)");
  cmd->add_option("--output", args->output, "CSV file to write")->required();
  add_noise_overrides(cmd, &args->noise);
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
