// The converted Stanford lap (sideslip convert: 55,001 samples, 192,504 frames) written as
// candump text and read back by the zero-copy scanner, by read_candump_file and by the
// parser it replaced (reference_candump.hpp): all three give exactly the converted frames.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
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
