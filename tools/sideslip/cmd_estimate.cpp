// sideslip estimate: run one estimator over a drive and write CSV.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "canlog/log_stream.hpp"
#include "canlog/vector_log.hpp"
#include "host/can_drive.hpp"
#include "host/cli_count.hpp"
#include "host/csv_output.hpp"
#include "host/dataset.hpp"
#include "host/input_map.hpp"
#include "host/metrics.hpp"
#include "host/output_file.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/commands.hpp"
#include "sideslip/core/consistency_monitor.hpp"

namespace sideslip::cli {

namespace {
struct EstimateArgs {
  std::string dataset;
  std::string log;
  std::string dbc;
  std::string inputs;
  std::string truth;
  std::string output_log;
  std::size_t transmit_lag = 0;
  std::string vehicle;
  std::string estimator = "fgls";
  std::size_t window = 5;
  bool window_given = false;  // --window on the command line (5 is also fgls's default)
  std::string prior_mode = "paper";
  bool prior_mode_given = false;
  std::optional<std::size_t> lag;
  bool use_float = false;
  std::optional<double> offset_walk;
  bool ay_offset = false;
  bool no_monitor = false;
  std::optional<double> model_sigma_base;
  std::optional<double> model_sigma_rear_slip_fraction;
  std::optional<double> mismatch_sigma_floor;
  std::optional<double> mismatch_sigma_fraction;
  std::optional<double> blend_linear_weight;
  std::optional<double> blend_friction_margin;
  std::optional<int> blend_sigma_power;
  std::optional<double> road_mu;
  SaturatingOverrides saturating;
  std::string output;
  std::string json;
  NoiseOverrides noise;
};

// Prints the RMSE line and, with --json, writes the scores (docs/cli-json.md, `estimate`).
void print_rmse(const EstimateArgs& a, const std::string& name,
                const std::vector<host::EstimateRow>& rows, const host::Dataset& truth) {
  const host::Scores s = host::score(name, rows, truth.beta_true_rad, truth.yaw_rate_radps);
  const auto& n = s.span_samples;
  std::printf("beta RMSE (deg): first half %s, second half %s, whole %s\n",
              host::table_figure(s.beta_rmse_deg[0], n[0]).c_str(),
              host::table_figure(s.beta_rmse_deg[1], n[1]).c_str(),
              host::table_figure(s.beta_rmse_deg[2], n[2]).c_str());
  if (a.json.empty()) return;
  host::write_text_file(
      a.json, fmt::format("{{\n  \"estimator\": \"{}\",\n  \"samples\": {},\n  \"beta_rmse_deg\": "
                          "{{\"first_half\": {}, \"second_half\": {}, \"whole\": {}}},\n"
                          "  \"yaw_rate_rmse_dps\": {{\"first_half\": {}, \"second_half\": "
                          "{}, \"whole\": {}}}\n}}\n",
                          name, rows.size(), host::json_figure(s.beta_rmse_deg[0], n[0]),
                          host::json_figure(s.beta_rmse_deg[1], n[1]),
                          host::json_figure(s.beta_rmse_deg[2], n[2]),
                          host::json_figure(s.yaw_rate_rmse_dps[0], n[0]),
                          host::json_figure(s.yaw_rate_rmse_dps[1], n[1]),
                          host::json_figure(s.yaw_rate_rmse_dps[2], n[2])));
}

// The consistency monitor's options, as --dataset and --log (kf, batch) both pass them.
void set_monitor_options(const EstimateArgs& a, host::RunOptions* o) {
  o->consistency_monitor = !a.no_monitor;
  o->model_sigma_base_rad = a.model_sigma_base;
  o->model_sigma_rear_slip_fraction = a.model_sigma_rear_slip_fraction;
  o->mismatch_sigma_floor_rad = a.mismatch_sigma_floor;
  o->mismatch_sigma_fraction = a.mismatch_sigma_fraction;
  o->road_mu = a.road_mu;
}

// The options every estimator takes from the command line, as --dataset and --log set them.
void set_common_options(const EstimateArgs& a, host::RunOptions* opt) {
  opt->blend_linear_weight = a.blend_linear_weight;
  opt->blend_friction_margin = a.blend_friction_margin;
  opt->blend_sigma_power = a.blend_sigma_power;
  opt->window = a.window;
  opt->lag = a.lag;
  opt->use_float = a.use_float;
  set_monitor_options(a, opt);
}

// The blend's run options as --dataset builds them (the saturating vehicle file, its
// [nonlinear] settings and the overrides, the blend's weight and margin, the monitor options,
// the file's [monitor] band and [blend] weight), checked as run_estimator checks them.
host::RunOptions blend_run(const EstimateArgs& a, const RunVehicles& vehicles) {
  if (a.transmit_lag != 0) {
    throw host::InputError("option --transmit-lag: the blend runs at lag 0 only");
  }
  host::RunOptions opt = saturating_run(vehicles.saturating, a.saturating, false, 0, a.window);
  opt.kind = host::EstimatorKind::kBlend;
  set_common_options(a, &opt);
  host::check_run_options(opt);
  return host::with_file_settings(vehicles.saturating, opt);
}

// The window options where nothing reads them are refused, naming them: kf and batch have no
// window and no lag (the CSV was the same with any), and the prior mode is the fixed-lag
// smoother's (the saturating smoother's window has its own prior). With --log the ECU's fgls
// runs under kf and batch too, and its prior mode shapes the frames --output-log writes.
void check_window_options_used(const EstimateArgs& a) {
  if (a.estimator == "kf" || a.estimator == "batch") {
    const char* what =
        a.estimator == "kf" ? "kf is a causal filter" : "batch solves the whole drive";
    if (a.window_given) {
      throw host::InputError(fmt::format(
          "option --window: {} (no window; --window is for fgls, nonlinear, adaptive and blend)",
          what));
    }
    if (a.lag) {
      throw host::InputError(fmt::format(
          "option --lag: {} (no lag; --lag is for fgls, nonlinear, adaptive and blend)", what));
    }
    if (a.prior_mode_given && a.log.empty()) {
      throw host::InputError(
          fmt::format("option --prior-mode: {} (no window prior; --prior-mode is for fgls)", what));
    }
  }
  if (a.prior_mode_given &&
      (a.estimator == "nonlinear" || a.estimator == "adaptive" || a.estimator == "blend")) {
    throw host::InputError(fmt::format(
        "option --prior-mode: for fgls only (the {} estimator's window prior is its own)",
        a.estimator));
  }
}

// --log: the firmware application run offline over a candump log. Its estimator is fgls (the
// ECU's) or, with --estimator blend, the blend (as sideslip-ecu-blend.elf); kf and batch run
// afterwards on the samples it assembled.
void run_log(const EstimateArgs& a, const RunVehicles& vehicles) {
  if (a.estimator == "nonlinear" || a.estimator == "adaptive") {
    throw host::InputError("option --estimator: " + a.estimator +
                           " runs from --dataset only (the ECU application runs fgls or blend)");
  }
  const bool blend = a.estimator == "blend";
  host::check_blend_options_only_with_blend(
      a.blend_linear_weight || a.blend_friction_margin || a.blend_sigma_power, blend);
  // The blend's saturating smoother takes [nonlinear]'s noise (as with --dataset).
  const host::VehicleFile& vehicle = blend ? vehicles.saturating : vehicles.linear;
  if (a.ay_offset || a.offset_walk) {
    throw host::InputError(
        "options --ay-offset / --ay-offset-walk: with --log, fgls is the ECU application's "
        "two-state smoother (the a_y-offset smoother runs from --dataset)");
  }
  if (a.no_monitor && a.estimator == "fgls") {
    throw host::InputError(
        "option --no-monitor: with --log, fgls is the ECU application's smoother, which carries "
        "its consistency monitor (the plain smoother runs from --dataset)");
  }
  if (a.road_mu && a.estimator == "fgls") {
    throw host::InputError(
        "option --road-mu: with --log, fgls is the ECU application's smoother, whose monitor "
        "takes the road friction from the vehicle file's [monitor] road_mu (the option works "
        "with --dataset, and with --log for kf and batch)");
  }
  if ((a.model_sigma_base || a.model_sigma_rear_slip_fraction) && a.estimator == "fgls") {
    throw host::InputError(
        "options --model-sigma-base / --model-sigma-rear-slip-fraction: with --log, fgls is the "
        "ECU application's smoother, whose monitor has the built-in band or the vehicle file's "
        "[monitor] table (the options work with --dataset)");
  }
  if ((a.mismatch_sigma_floor || a.mismatch_sigma_fraction) && a.estimator == "fgls") {
    throw host::InputError(
        "options --mismatch-sigma-floor / --mismatch-sigma-fraction: with --log, fgls is the "
        "ECU application's smoother, whose monitor has the built-in floor (the options work "
        "with --dataset)");
  }
  // --inputs: the car's own layout, decoded at run time; else this build's dbc/sideslip.dbc.
  std::optional<host::InputMap> map;
  if (a.inputs.empty()) {
    host::check_dbc_matches_build(a.dbc);
  } else {
    map = host::load_input_map(a.inputs, a.dbc);
  }
  host::EcuRunOptions opt;
  opt.prior_mode =
      a.prior_mode == "marginal" ? core::PriorMode::kMarginal : core::PriorMode::kPaper;
  opt.window = a.window;
  opt.lag = a.lag;
  opt.use_float = a.use_float;
  if (blend) opt.blend = blend_run(a, vehicles);
  // Everything the run would refuse (the window and lags, the blend's configuration: a missing
  // tyre mu, a weight out of range) is refused here, before the log is read.
  host::check_ecu_run(vehicle, opt, a.transmit_lag);
  // candump, Vector ASC or BLF, chosen by content. On this build's own layout the log is
  // parsed on a reader thread while the ECU application runs (canlog::LogStream); a car layout
  // is transcoded from the frames read in one go.
  std::size_t frame_count = 0;
  host::EcuRunResult r;
  if (map) {
    const canlog::ReadResult in = canlog::read_log(a.log);
    frame_count = in.frames.size();
    r = host::run_ecu_on_car_bus(*map, in.frames, vehicle, opt, a.transmit_lag);
  } else {
    const std::unique_ptr<canlog::LogStream> in = canlog::LogStream::open(a.log);
    r = host::run_ecu_offline(vehicle, in.get(), opt, a.transmit_lag);
    frame_count = in->frames_handed_out();
  }
  if (frame_count == 0) {
    // Exit 3, as for a corrupt log (docs/logs.md).
    throw std::runtime_error(fmt::format("{}:0: no CAN frames: nothing to estimate", a.log));
  }
  if (r.rows.empty()) {
    // Frames, but none the layout maps (another car's bus, frames shorter than their DLC): no
    // step, so no estimate; with --truth the rows would all be placeholders (beta 0) scored as
    // if estimated. Exit 3, as for a log with no frame.
    throw std::runtime_error(fmt::format(
        "{}:0: {} CAN frames but no estimator step (no frame carried the inputs the layout "
        "maps; ecu counters: {} accepted, {} ignored id, {} rejected length): nothing to "
        "estimate",
        a.log, frame_count, r.counters.accepted, r.counters.ignored_id,
        r.counters.rejected_length));
  }
  if (a.estimator != "fgls" && !blend) {
    // kf and batch run on the samples the ECU assembled from the frames.
    host::RunOptions ro;
    ro.kind = a.estimator == "kf" ? host::EstimatorKind::kKalman : host::EstimatorKind::kBatch;
    ro.use_float = a.use_float;
    set_monitor_options(a, &ro);
    const auto est = host::run_estimator(vehicle, r.samples, ro);
    for (std::size_t k = 0; k < est.size(); ++k) r.rows[k].estimate = est[k];
  }
  std::vector<double> t;
  std::vector<host::EstimateRow> rows;
  host::Dataset truth;
  std::vector<long> match;
  if (!a.truth.empty()) {
    // Checked before any output is written.
    truth = host::load_dataset(a.truth);
    if (!a.json.empty() && !truth.has_beta_true()) {
      throw host::InputError(
          fmt::format("option --json: needs beta_true ({}/beta_true.txt is missing)", a.truth));
    }
    host::check_truth_spans_log(r.rows, truth, a.truth);
    match = host::match_rows_to_dataset(r.rows, truth);
  }
  if (!a.output_log.empty()) {
    host::write_file_atomically(a.output_log, [&](const std::filesystem::path& p) {
      canlog::write_candump_file(p.string(), r.output_frames);
    });
  }
  if (!a.truth.empty()) {
    // One row per sample of the text drive the log came from.
    t = truth.t_s;
    rows.resize(truth.size());
    for (std::size_t k = 0; k < truth.size(); ++k) {
      if (match[k] >= 0) {
        rows[k] = r.rows[static_cast<std::size_t>(match[k])].estimate;
      } else {
        rows[k].status = core::kStatusNoEstimate;
      }
    }
  } else {
    for (const host::EcuRow& row : r.rows) {
      t.push_back(row.t_s);
      rows.push_back(row.estimate);
    }
  }
  host::write_text_file(a.output, host::format_estimate_csv(t, rows, truth.beta_true_rad));
  const auto& c = r.counters;
  std::printf(
      "ecu offline: %zu frames, %u accepted, %u steps (%u by timer), rejected: crc %u, "
      "counter repeated %u, counter jump %u, length %u, initializing %u, signal %u; e2e "
      "timeouts %u -> %s\n",
      frame_count, c.accepted, c.transmitted, c.timer_steps, c.rejected_crc,
      c.rejected_counter_repeated, c.rejected_counter_jump, c.rejected_length,
      c.rejected_initializing, c.rejected_signal, c.e2e_timeouts, a.output.c_str());
  if (truth.has_beta_true()) print_rmse(a, "log", rows, truth);
}

// An output that is an input, or two outputs on one path, is refused before anything is read.
void refuse_output_clashes(const EstimateArgs& a) {
  std::vector<host::NamedPath> inputs = {
      {"--vehicle", a.vehicle}, {"--log", a.log}, {"--dbc", a.dbc}, {"--inputs", a.inputs}};
  if (!a.dataset.empty()) {
    for (auto& in : host::dataset_inputs("--dataset", a.dataset)) inputs.push_back(std::move(in));
  }
  if (!a.truth.empty()) {
    for (auto& in : host::dataset_inputs("--truth", a.truth)) inputs.push_back(std::move(in));
  }
  host::refuse_output_clashes(
      {{"--output", a.output}, {"--json", a.json}, {"--output-log", a.output_log}}, inputs);
}

void run(const EstimateArgs& a) {
  refuse_output_clashes(a);
  if (!a.json.empty() && !a.log.empty() && a.truth.empty()) {
    throw host::InputError("option --json: needs beta_true (--truth with beta_true.txt)");
  }
  // With --log the saturating smoother runs inside the blend only (nonlinear, adaptive are
  // refused there), so the same check holds for both paths.
  check_saturating_options_used(
      a.saturating,
      a.estimator == "nonlinear" || a.estimator == "adaptive" || a.estimator == "blend",
      a.estimator == "adaptive", "--estimator nonlinear, adaptive or blend",
      "--estimator adaptive");
  check_window_options_used(a);
  const RunVehicles vehicles = load_run_vehicles(a.vehicle, a.noise);
  if (!a.log.empty()) {
    run_log(a, vehicles);
    return;
  }
  const host::Dataset data = host::load_dataset(a.dataset);
  host::check_sample_period(data, vehicles.linear.estimator.sample_period_s, a.dataset);
  // Refused before the CSV is written, so a failed --json loses no earlier output.
  if (!a.json.empty() && !data.has_beta_true()) {
    throw host::InputError(fmt::format("option --json: {}/beta_true.txt is missing", a.dataset));
  }
  const bool saturating = a.estimator == "nonlinear" || a.estimator == "adaptive";
  const bool blend = a.estimator == "blend";
  host::RunOptions opt;
  if (saturating || blend) {
    opt = saturating_run(vehicles.saturating, a.saturating, a.estimator == "adaptive", 0, a.window);
  }
  opt.kind = a.estimator == "kf"      ? host::EstimatorKind::kKalman
             : a.estimator == "batch" ? host::EstimatorKind::kBatch
             : saturating             ? host::EstimatorKind::kSaturating
             : blend                  ? host::EstimatorKind::kBlend
                                      : host::EstimatorKind::kFixedLag;
  opt.prior_mode =
      a.prior_mode == "marginal" ? core::PriorMode::kMarginal : core::PriorMode::kPaper;
  opt.offset_walk_mps2 = a.offset_walk;
  opt.ay_offset = a.ay_offset;
  set_common_options(a, &opt);
  // The file's [monitor] band and [blend] weight where the options leave them, so that the
  // summary below names what runs.
  opt = host::with_file_settings(vehicles.for_run(opt), opt);
  const auto rows = host::run_estimator(vehicles.for_run(opt), data.samples<double>(), opt);
  host::write_text_file(a.output, host::format_estimate_csv(data.t_s, rows, data.beta_true_rad));
  std::printf("%s: %zu samples -> %s\n", host::describe(opt).c_str(), rows.size(),
              a.output.c_str());
  if (data.has_beta_true()) print_rmse(a, host::describe(opt), rows, data);
}
}  // namespace

void register_estimate_command(CLI::App& app) {
  // The help's defaults are the core's (one source, not a copy in the text).
  const core::ConsistencyMonitorConfig<double> kMonitorDefaults{};
  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = app.add_subcommand("estimate", "Run one estimator over a drive, write CSV");
  CLI::Option* dataset =
      cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
          ->check(CLI::ExistingDirectory);
  CLI::Option* log =
      cmd->add_option(
             "--log", args->log,
             "CAN log: candump, Vector ASC or BLF, chosen by content (runs the ECU application)")
          ->check(CLI::ExistingFile)  // as `sideslip log`: a missing log is a bad option, exit 2
          ->excludes(dataset);
  dataset->excludes(log);
  cmd->add_option("--dbc", args->dbc,
                  "with --log: the bus DBC (must match this build, unless --inputs maps it)")
      ->needs(log);
  cmd->add_option("--inputs", args->inputs,
                  "with --log: input map (TOML) naming the car DBC's signals (docs/input-map.md)")
      ->needs(log);
  cmd->add_option("--truth", args->truth, "with --log: text drive the log came from (beta_true)")
      ->needs(log)
      ->check(CLI::ExistingDirectory);
  CLI::Option* output_log =
      cmd->add_option("--output-log", args->output_log, "with --log: write the transmitted frames")
          ->needs(log);
  // The CSV is the same at every transmit lag: without --output-log the option does nothing.
  cmd->add_option("--transmit-lag", args->transmit_lag,
                  "with --output-log: lag of the transmitted estimate (default 0, as "
                  "sideslip-ecu)")
      ->check(host::decimal_count())
      ->needs(log)
      ->needs(output_log);
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML file")->required();
  cmd->add_option("--estimator", args->estimator,
                  "fgls | kf | batch | nonlinear (saturating tyres) | adaptive (saturating tyres "
                  "+ online stiffness) | blend (kf and nonlinear averaged, lag 0)")
      ->check(CLI::IsMember({"fgls", "kf", "batch", "nonlinear", "adaptive", "blend"}));
  CLI::Option* window =
      cmd->add_option("--window", args->window,
                      "window length M (fgls 1..20; nonlinear, adaptive, blend: their own range; "
                      "not kf or batch)")
          ->check(host::decimal_count());
  CLI::Option* prior_mode = cmd->add_option("--prior-mode", args->prior_mode,
                                            "paper | marginal (fgls, and the ECU's with --log)")
                                ->check(CLI::IsMember({"paper", "marginal"}));
  cmd->add_option("--lag", args->lag, "report each sample at this lag (default M-1)")
      ->check(host::decimal_count());
  cmd->add_flag("--float", args->use_float, "run the float build of the estimator");
  cmd->add_flag("--ay-offset", args->ay_offset,
                "fgls: 3-state smoother with a random-walk a_y offset, settings from the vehicle "
                "file's [ay_offset] (exact marginalisation)");
  cmd->add_option("--ay-offset-walk", args->offset_walk,
                  "fgls: the 3-state smoother with this sigma of the offset's random walk per "
                  "sample (m/s^2; overrides [ay_offset] offset_walk_mps2)");
  cmd->add_flag("--no-monitor", args->no_monitor,
                "fgls and kf without the consistency monitor (fgls: the paper's plain smoother; "
                "not with --log)");
  cmd->add_option("--model-sigma-base", args->model_sigma_base,
                  fmt::format("the monitor's model band: base sigma added to sigma_beta, rad "
                              "(default: the vehicle file's [monitor] model_sigma_base_rad, "
                              "else {}; docs/consistency-monitor.md)",
                              kMonitorDefaults.model_sigma_base_rad));
  cmd->add_option("--model-sigma-rear-slip-fraction", args->model_sigma_rear_slip_fraction,
                  fmt::format("the monitor's model band: sigma_beta gets this fraction of the "
                              "rear slip angle in quadrature (default: the vehicle file's "
                              "[monitor] model_sigma_rear_slip_fraction, else {})",
                              kMonitorDefaults.model_sigma_rear_slip_fraction));
  cmd->add_option("--mismatch-sigma-floor", args->mismatch_sigma_floor,
                  fmt::format("the monitor's sigma_beta floor while mismatched, rad (default "
                              "{}; docs/consistency-monitor.md)",
                              kMonitorDefaults.mismatch_sigma_floor_rad));
  cmd->add_option("--mismatch-sigma-fraction", args->mismatch_sigma_fraction,
                  fmt::format("while mismatched, sigma_beta is at least this fraction of |beta| "
                              "(default {})",
                              kMonitorDefaults.mismatch_sigma_fraction));
  cmd->add_option("--blend-linear-weight", args->blend_linear_weight,
                  "blend: weight w0 of the Kalman filter, 0..1 (default: the vehicle file's "
                  "[blend] linear_weight, else 0.8; the saturating smoother gets the rest)");
  cmd->add_option("--blend-sigma-power", args->blend_sigma_power,
                  "blend: how the weight follows the two models' sigma_beta, 0 (fixed w0) .. 3 "
                  "(default: the vehicle file's [blend] sigma_power, else 0)")
      ->check(host::decimal_count());
  cmd->add_option("--blend-friction-margin", args->blend_friction_margin,
                  "blend: a measured |a_y| above this times the believed mu g is a model "
                  "mismatch, 0.5..10 (default 0.7)");
  cmd->add_option("--road-mu", args->road_mu,
                  "the believed road friction (peak a_y / g, [0.05, 3]): arms the monitor's "
                  "friction gate, which flags a |a_y| near it as a model mismatch (not with "
                  "blend; docs/consistency-monitor.md)");
  cmd->add_option("--output", args->output, "CSV file to write")->required();
  cmd->add_option(
      "--json", args->json,
      "also write the beta / yaw-rate RMSE as JSON (needs beta_true; docs/cli-json.md)");
  add_noise_overrides(cmd, &args->noise);
  add_saturating_options(cmd, &args->saturating);
  cmd->callback([args, dataset, log, window, prior_mode]() {
    args->window_given = window->count() != 0;
    args->prior_mode_given = prior_mode->count() != 0;
    if (dataset->count() == 0 && log->count() == 0) {
      throw CLI::RequiredError("--dataset or --log");
    }
    if (log->count() != 0 && args->dbc.empty()) throw CLI::RequiredError("--dbc (with --log)");
    run(*args);
  });
}

}  // namespace sideslip::cli
