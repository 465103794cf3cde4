// The CAN side of a drive on the host: text drive -> candump log (convert),
// candump log -> the ECU application run offline (estimate --log).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "canlog/log_stream.hpp"
#include "host/dataset.hpp"
#include "host/run_estimators.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/firmware/ecu_app.hpp"

namespace sideslip::host {

// Each message at its own cycle time and phase within the 10 ms sample
// period (speed every 20 ms); the yaw rate goes last because its arrival
// completes a cycle and triggers the estimator step (firmware/sample_assembler.hpp).
struct ConvertOptions {
  std::string interface_name{"can0"};
  std::int64_t speed_phase_us{1000};
  std::int64_t steering_phase_us{3000};
  std::int64_t lateral_accel_phase_us{5000};
  std::int64_t yaw_rate_phase_us{7000};
  // Set (sideslip convert): a yaw rate, a_y, steering angle or speed outside its DBC signal's
  // range is refused, naming DATASET/FILE:LINE, rather than clamped into a valid-looking frame
  // (the text path rejects the same sample). Unset (simulate's can.log, tests): clamped.
  std::string refuse_out_of_range_in;  // the drive folder to name; empty: clamp
};

// Stanford text drive -> frames quantised by the DBC, counters and CRCs filled in.
std::vector<canlog::LogFrame> convert_to_frames(const Dataset& d, const VehicleFile& v,
                                                const ConvertOptions& o = {});

// Checks that a DBC file describes the same messages and signals as the
// codec this build was generated from; throws InputError naming the first
// difference (file:line:column).
void check_dbc_matches_build(const std::string& dbc_path);

// Window length the ECU application is built with (firmware/).
constexpr std::size_t kEcuWindow = 5;

struct EcuRunOptions {
  core::PriorMode prior_mode{core::PriorMode::kPaper};
  std::size_t window{5};
  std::optional<std::size_t> lag;  // CSV lag (default M-1, the blend's 0)
  bool use_float{false};
  // Set: the application runs the Kalman/saturating blend (firmware/ecu_estimator.hpp, as
  // sideslip-ecu-blend.elf: monitor rings of 100 cells, at most 8 Gauss-Newton iterations)
  // configured from the vehicle file and these options (blend_options_for: a tyre mu is
  // needed), at lag 0 only; else the fixed-lag smoother.
  std::optional<RunOptions> blend;
};

struct EcuRow {
  double t_s{0};
  EstimateRow estimate{};
  std::uint8_t stale_mask{0};
  std::uint8_t estimate_state{0};
};

struct EcuRunResult {
  std::vector<EcuRow> rows;                     // one per step, at the CSV lag
  std::vector<canlog::LogFrame> output_frames;  // what the ECU transmits (at output_lag)
  std::vector<core::Sample<double>> samples;    // the assembled input of each step (NaN = stale)
  firmware::EcuCounters counters{};
};

// Runs the firmware application over the frames exactly as the ECU does:
// on_timer() then on_frame() for every frame, in order. The transmitted lag
// is 0 unless transmit_lag is given (the CSV lag is options.lag).
EcuRunResult run_ecu_offline(const VehicleFile& v, const std::vector<canlog::LogFrame>& frames,
                             const EcuRunOptions& options, std::size_t transmit_lag = 0);
// The same over a log parsed on its reader thread as the run goes (`sideslip estimate --log`):
// the same result as over read_log()'s frames. The stream's parse error propagates (after the
// frames before it have run; the result is then not returned).
EcuRunResult run_ecu_offline(const VehicleFile& v, canlog::LogStream* frames,
                             const EcuRunOptions& options, std::size_t transmit_lag = 0);

// The checks run_ecu_offline makes before its first frame (the window and lags against the
// build; with the blend, its configuration as the application would take it), for a caller that
// wants them before it reads a log: throws InputError naming the option or field.
void check_ecu_run(const VehicleFile& v, const EcuRunOptions& options,
                   std::size_t transmit_lag = 0);

// Matches step rows to the text drive by time (the sample whose time is the
// latest not after the step, within one sample period) and returns, per
// dataset row, the index of its step row or -1.
std::vector<long> match_rows_to_dataset(const std::vector<EcuRow>& rows, const Dataset& d);

// Refuses (InputError naming DIR/t.txt and the line) a time a CAN log cannot carry: outside
// [0, 1e9) s (its timestamps are microseconds from 0).
void check_log_times(const Dataset& d, const std::string& dir);

// Refuses (InputError naming the folder) a --truth drive that is not the one the log came from:
// the log's steps must start and end within ten sample periods of the drive's first and last
// samples (a drive cut short or another drive would score samples the log never estimated,
// or drop steps it did).
void check_truth_spans_log(const std::vector<EcuRow>& rows, const Dataset& d,
                           const std::string& truth_dir);

}  // namespace sideslip::host
