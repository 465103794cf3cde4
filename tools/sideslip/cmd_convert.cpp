// sideslip convert: a Stanford-layout text drive -> a candump log via the DBC.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/input_map.hpp"
#include "host/output_file.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/commands.hpp"

namespace sideslip::cli {

namespace {
struct ConvertArgs {
  std::string dataset;
  std::string dbc;
  std::string inputs;
  std::string vehicle;
  std::string output;
  host::ConvertOptions options;
};

void run(const ConvertArgs& a) {
  std::vector<host::NamedPath> inputs = host::dataset_inputs("--dataset", a.dataset);
  inputs.insert(inputs.end(), {{"--dbc", a.dbc}, {"--inputs", a.inputs}, {"--vehicle", a.vehicle}});
  host::refuse_output_clashes({{"--output", a.output}}, inputs);
  // --inputs: the car's own layout, encoded at run time; else this build's dbc/sideslip.dbc.
  std::optional<host::InputMap> map;
  if (a.inputs.empty()) {
    host::check_dbc_matches_build(a.dbc);
  } else {
    map = host::load_input_map(a.inputs, a.dbc);
  }
  const host::VehicleFile vehicle = host::load_vehicle_file(a.vehicle);
  const host::Dataset data = host::load_dataset(a.dataset);
  // Both layouts: times a log can carry, stepping by the file's period (the messages' cycle
  // times and phases assume it).
  host::check_log_times(data, a.dataset);
  host::check_sample_period(data, vehicle.estimator.sample_period_s, a.dataset);
  std::vector<canlog::LogFrame> frames;
  std::size_t saturated = 0;
  std::string flagged;
  if (map) {
    host::MappedConvertResult mapped =
        host::convert_to_mapped_frames(data, vehicle, *map, a.options);
    frames = std::move(mapped.frames);
    saturated = mapped.saturated_values;
    // MappedInput order.
    constexpr const char* kNames[host::kMappedInputCount] = {"yaw_rate", "lateral_accel",
                                                             "steering_angle", "speed"};
    std::string unflagged;
    for (std::size_t i = 0; i < host::kMappedInputCount; ++i) {
      flagged += fmt::format("{}{} {}", i == 0 ? "" : ", ", kNames[i], mapped.flagged_samples[i]);
      if (mapped.clamped_unflagged_samples[i] != 0) {
        unflagged += fmt::format(" {} {}", kNames[i], mapped.clamped_unflagged_samples[i]);
      }
    }
    if (!unflagged.empty()) {
      flagged += "; clamped without a qualifier or invalid value to flag them:" + unflagged;
    }
  } else {
    host::ConvertOptions options = a.options;
    options.refuse_out_of_range_in = a.dataset;  // this layout has no qualifier to flag them
    frames = host::convert_to_frames(data, vehicle, options);
  }
  host::write_file_atomically(a.output, [&](const std::filesystem::path& p) {
    canlog::write_candump_file(p.string(), frames);
  });
  std::printf("convert: %zu samples -> %zu frames -> %s\n", data.size(), frames.size(),
              a.output.c_str());
  if (saturated != 0) {
    std::printf("convert: %zu values clamped to the DBC's range or field width\n", saturated);
  }
  if (map) {
    // Printed always, so a test can read zeros as well.
    std::printf("convert: samples flagged unusable (out of the layout's range): %s\n",
                flagged.c_str());
  }
}
}  // namespace

void register_convert_command(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "Turn a text drive into a candump CAN log");
  cmd->add_option("--dataset", args->dataset, "folder in the Stanford text layout")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--dbc", args->dbc,
                  "the bus DBC (must match this build's codec, unless --inputs maps it)")
      ->required();
  cmd->add_option("--inputs", args->inputs,
                  "input map (TOML) naming the DBC's signals: encode into that layout "
                  "(docs/input-map.md)");
  cmd->add_option("--vehicle", args->vehicle, "vehicle TOML (steering ratio, sample period)")
      ->required();
  cmd->add_option("--output", args->output, "candump log to write")->required();
  // Checked here, as the writer would refuse it at the first frame (exit 3, not naming the
  // option).
  cmd->add_option("--interface", args->options.interface_name,
                  "interface name in the log (printable ASCII, no spaces)")
      ->check(
          [](const std::string& name) {
            const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
              return c >= 0x21 && c <= 0x7E;
            });
            return ok ? std::string{}
                      : "'" + name + "' is not an interface name (printable ASCII, no spaces)";
          },
          "INTERFACE");
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
