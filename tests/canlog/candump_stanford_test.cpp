// The converted Stanford lap (sideslip convert: 55,001 samples, 192,504 frames) written as
// candump text and read back by the zero-copy scanner, by read_candump_file and by the
// parser it replaced (reference_candump.hpp): all three give exactly the converted frames; and
// the ECU run over the lap streamed as ASC (canlog::LogStream) equals the run over its frames.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "canlog/log_stream.hpp"
#include "canlog/vector_log.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"
#include "reference_candump.hpp"
#include "test_support.hpp"

namespace {

using sideslip::canlog::LogFrame;

TEST(CandumpStanford, ScannerFileReaderAndReferenceAgreeOverTheConvertedLap) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto ds = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto vehicle = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm.toml");
  const std::vector<LogFrame> frames = sideslip::host::convert_to_frames(ds, vehicle);
  ASSERT_EQ(ds.size(), 55001U);
  ASSERT_EQ(frames.size(), 192504U);
  std::ostringstream os;
  sideslip::canlog::write_candump(os, frames);
  const std::string text = os.str();

  sideslip::canlog::CandumpScanner scanner(text, "lap.log");
  sideslip::canlog::LogFrameView v;
  std::size_t k = 0;
  while (scanner.next(&v)) {
    ASSERT_LT(k, frames.size());
    LogFrame f;
    f.timed = v.timed;
    f.interface_name = std::string(v.interface_name);
    f.len8_dlc = v.len8_dlc;
    f.direction = v.direction;
    ASSERT_EQ(f, frames[k]) << "line " << scanner.line_number();
    ++k;
  }
  EXPECT_EQ(k, frames.size());

  std::istringstream in(text);
  const auto ref = sideslip::canlog::reference::read_all(in, "lap.log");
  ASSERT_FALSE(ref.failed) << ref.error;
  EXPECT_EQ(ref.frames, frames);

  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / "sideslip_candump_stanford_test.log";
  sideslip::canlog::write_candump_file(tmp.string(), frames);
  const auto from_file = sideslip::canlog::read_candump_file(tmp.string());
  std::filesystem::remove(tmp);
  EXPECT_EQ(from_file.skipped_count, 0U);
  EXPECT_EQ(from_file.frames, frames);
}

}  // namespace

namespace {

// `sideslip estimate --log` runs the ECU over a canlog::LogStream (the log parsed on a reader
// thread as the run goes): over the converted lap, as Vector ASC text, it must give what the run
// over the frames read in one go gives, bit for bit (rows, transmitted frames, samples,
// counters), in double and in float.
TEST(CandumpStanford, EcuOverTheStreamedAscLapEqualsTheRunOverItsFrames) {
  SIDESLIP_REQUIRE_STANFORD();
  const auto ds = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const auto vehicle = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm.toml");
  const std::vector<LogFrame> frames = sideslip::host::convert_to_frames(ds, vehicle);
  std::ostringstream os;
  sideslip::canlog::write_asc(os, frames);
  const std::string asc = os.str();
  const sideslip::canlog::ReadResult read = sideslip::canlog::read_asc(asc, "lap.asc");
  ASSERT_EQ(read.frames.size(), frames.size());
  for (const bool use_float : {false, true}) {
    sideslip::host::EcuRunOptions opt;
    opt.use_float = use_float;
    const auto want = sideslip::host::run_ecu_offline(vehicle, read.frames, opt);
    sideslip::canlog::LogStream stream(asc, "lap.asc");
    const auto got = sideslip::host::run_ecu_offline(vehicle, &stream, opt);
    EXPECT_EQ(stream.frames_handed_out(), frames.size());
    ASSERT_EQ(got.rows.size(), want.rows.size());
    ASSERT_GT(got.rows.size(), 54000U);
    for (std::size_t k = 0; k < got.rows.size(); ++k) {
      const auto& g = got.rows[k];
      const auto& w = want.rows[k];
      ASSERT_EQ(std::memcmp(&g.t_s, &w.t_s, sizeof(double)), 0) << k;
      ASSERT_EQ(std::memcmp(&g.estimate.beta_rad, &w.estimate.beta_rad, sizeof(double)), 0) << k;
      ASSERT_EQ(std::memcmp(&g.estimate.beta_sigma_rad, &w.estimate.beta_sigma_rad, sizeof(double)),
                0)
          << k;
      ASSERT_EQ(std::memcmp(&g.estimate.yaw_rate_radps, &w.estimate.yaw_rate_radps, sizeof(double)),
                0)
          << k;
      ASSERT_EQ(g.estimate.status, w.estimate.status) << k;
      ASSERT_EQ(g.stale_mask, w.stale_mask) << k;
      ASSERT_EQ(g.estimate_state, w.estimate_state) << k;
    }
    EXPECT_EQ(got.output_frames, want.output_frames);
    ASSERT_EQ(got.samples.size(), want.samples.size());
    EXPECT_EQ(std::memcmp(got.samples.data(), want.samples.data(),
                          got.samples.size() * sizeof(got.samples[0])),
              0);
    EXPECT_EQ(std::memcmp(&got.counters, &want.counters, sizeof(got.counters)), 0);
  }
}

}  // namespace
