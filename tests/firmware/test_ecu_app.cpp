// The ECU application on frames: the CAN path reproduces the text path, E2E
// faults are rejected and counted without touching the estimate, a silent
// input turns the status degraded and recovers, and convert writes what the
// DBC promises.
#include <gtest/gtest.h>

#include <map>
#include <vector>

#include "../core/test_support.hpp"
#include "host/can_drive.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/hal/e2e.hpp"

namespace {

using sideslip::canlog::LogFrame;
using sideslip::host::Dataset;
using sideslip::host::VehicleFile;

VehicleFile ferrari() {
  return sideslip::host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                           "vehicles/ferrari_250lm.toml");
}

Dataset synthetic_dataset(std::size_t n) {
  const auto s = sideslip::test::synthetic_drive(n, 21);
  Dataset d;
  for (std::size_t k = 0; k < n; ++k) {
    d.t_s.push_back(100.0 + 0.01 * static_cast<double>(k));
    d.speed_mps.push_back(s[k].speed_mps);
    d.steering_angle_rad.push_back(s[k].steering_angle_rad);
    d.lateral_accel_mps2.push_back(s[k].lateral_accel_mps2);
    d.yaw_rate_radps.push_back(s[k].yaw_rate_radps);
  }
  return d;
}

sideslip::host::EcuRunResult run(const std::vector<LogFrame>& frames) {
  sideslip::host::EcuRunOptions o;
  o.prior_mode = sideslip::core::PriorMode::kMarginal;
  o.lag = 0;
  return sideslip::host::run_ecu_offline(ferrari(), frames, o, 0);
}

bool same_outputs(const sideslip::host::EcuRunResult& a, const sideslip::host::EcuRunResult& b) {
  if (a.output_frames.size() != b.output_frames.size()) return false;
  for (std::size_t i = 0; i < a.output_frames.size(); ++i) {
    if (!(a.output_frames[i] == b.output_frames[i])) return false;
  }
  return true;
}

TEST(Convert, EveryMessageAtItsCycleAndPhaseWithValidE2e) {
  const Dataset d = synthetic_dataset(400);
  const auto frames = sideslip::host::convert_to_frames(d, ferrari());
  std::map<std::uint32_t, std::vector<std::int64_t>> times;
  for (const LogFrame& f : frames) times[f.timed.frame.id].push_back(f.timed.timestamp_us);
  namespace bus = sideslip::bus;
  ASSERT_EQ(times[bus::EscYawRate::kId].size(), 400U);
  ASSERT_EQ(times[bus::EscLateralAccel::kId].size(), 400U);
  ASSERT_EQ(times[bus::SasSteeringAngle::kId].size(), 400U);
  ASSERT_EQ(times[bus::EscVehicleSpeed::kId].size(), 200U);
  for (std::size_t k = 1; k < 400; ++k) {
    EXPECT_EQ(times[bus::EscYawRate::kId][k] - times[bus::EscYawRate::kId][k - 1], 10000);
  }
  EXPECT_EQ(times[bus::EscVehicleSpeed::kId][1] - times[bus::EscVehicleSpeed::kId][0], 20000);
  // Distinct phases within the cycle, yaw rate last (it triggers the step).
  EXPECT_LT(times[bus::EscVehicleSpeed::kId][0], times[bus::SasSteeringAngle::kId][0]);
  EXPECT_LT(times[bus::SasSteeringAngle::kId][0], times[bus::EscLateralAccel::kId][0]);
  EXPECT_LT(times[bus::EscLateralAccel::kId][0], times[bus::EscYawRate::kId][0]);
  // Every frame carries its CRC and a counter incrementing by one.
  std::map<std::uint32_t, int> last_counter;
  for (const LogFrame& f : frames) {
    std::uint16_t id = 0;
    bus::for_each_message([&](auto m) {
      if (decltype(m)::kId == f.timed.frame.id) id = decltype(m)::kE2eDataId;
    });
    EXPECT_EQ(f.timed.frame.data[0], sideslip::hal::e2e_crc(f.timed.frame, id));
    const int c = sideslip::hal::e2e_counter(f.timed.frame);
    if (last_counter.count(f.timed.frame.id)) {
      EXPECT_EQ(c, (last_counter[f.timed.frame.id] + 1) % 16);
    }
    last_counter[f.timed.frame.id] = c;
  }
  // Quantised by the DBC: decoded yaw rate within half a resolution step.
  std::size_t k = 0;
  for (const LogFrame& f : frames) {
    if (f.timed.frame.id != bus::EscYawRate::kId) continue;
    bus::EscYawRate::Values<double> v;
    ASSERT_EQ(bus::EscYawRate::decode(f.timed.frame, &v), sideslip::hal::DecodeStatus::kOk);
    EXPECT_NEAR(v.yaw_rate_degps, d.yaw_rate_radps[k] * 57.29577951308232, 0.005 + 1e-12);
    ++k;
  }
}

TEST(EcuApp, BadCrcAndStuckCounterFramesAreRejectedAndCountedEstimateUnaffected) {
  const auto clean = sideslip::host::convert_to_frames(synthetic_dataset(600), ferrari());
  std::vector<LogFrame> faulty;
  int bad_crc = 0;
  int repeated = 0;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    faulty.push_back(clean[i]);
    if (i > 100 && i % 37 == 0) {  // a corrupted copy right after the good frame
      LogFrame f = clean[i];
      f.timed.frame.data[3] = static_cast<std::uint8_t>(f.timed.frame.data[3] ^ 0x5AU);
      f.timed.timestamp_us += 100;
      faulty.push_back(f);
      ++bad_crc;
    } else if (i > 100 && i % 41 == 0) {  // the same frame again: a stuck counter
      LogFrame f = clean[i];
      f.timed.timestamp_us += 100;
      faulty.push_back(f);
      ++repeated;
    }
  }
  const auto a = run(clean);
  const auto b = run(faulty);
  EXPECT_EQ(b.counters.rejected_crc, static_cast<std::uint32_t>(bad_crc));
  EXPECT_EQ(b.counters.rejected_counter_repeated, static_cast<std::uint32_t>(repeated));
  EXPECT_EQ(a.counters.rejected_crc, 0U);
  EXPECT_TRUE(same_outputs(a, b)) << "faulty frames changed the transmitted estimate";
}

TEST(EcuApp, SilentYawRateTurnsDegradedWithinStalenessLimitAndRecovers) {
  const auto clean = sideslip::host::convert_to_frames(synthetic_dataset(600), ferrari());
  const std::int64_t t_stop = clean.front().timed.timestamp_us + 2'000'000;  // 2 s in
  const std::int64_t t_resume = t_stop + 300'000;
  std::vector<LogFrame> frames;
  std::int64_t last_yaw_us = 0;
  for (const LogFrame& f : clean) {
    const bool yaw = f.timed.frame.id == sideslip::bus::EscYawRate::kId;
    if (yaw && f.timed.timestamp_us >= t_stop && f.timed.timestamp_us < t_resume) continue;
    if (yaw && f.timed.timestamp_us < t_stop) last_yaw_us = f.timed.timestamp_us;
    frames.push_back(f);
  }
  const auto r = run(frames);
  using sideslip::firmware::EstimateState;
  std::int64_t first_degraded = -1;
  std::int64_t first_valid_after = -1;
  for (const auto& row : r.rows) {
    const auto t = static_cast<std::int64_t>(std::llround(row.t_s * 1e6));
    if (t > t_stop && first_degraded < 0 &&
        row.estimate_state == static_cast<std::uint8_t>(EstimateState::kDegraded)) {
      first_degraded = t;
      EXPECT_NE(row.stale_mask &
                    sideslip::firmware::signal_bit(sideslip::firmware::InputSignal::kYawRate),
                0U);
    }
    if (t > t_resume && first_valid_after < 0 &&
        row.estimate_state == static_cast<std::uint8_t>(EstimateState::kValid)) {
      first_valid_after = t;
    }
    EXPECT_TRUE(std::isfinite(row.estimate.beta_rad));
  }
  ASSERT_GE(first_degraded, 0) << "never degraded";
  // Stale at the third missed cycle: age 30 ms, the staleness limit.
  EXPECT_EQ(first_degraded - last_yaw_us, 30'000);
  EXPECT_GE(r.counters.timer_steps, 29U);  // the 10 ms cycle went on without its trigger
  ASSERT_GE(first_valid_after, 0) << "never recovered";
  EXPECT_LE(first_valid_after - t_resume, 50'000);  // E2E re-validation: 3 frames
}

TEST(EcuApp, CanPathMatchesTextPathOnTheStanfordLap) {
  SIDESLIP_REQUIRE_STANFORD();
  const Dataset d = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const VehicleFile v = ferrari();
  const auto frames = sideslip::host::convert_to_frames(d, v);
  for (const auto mode :
       {sideslip::core::PriorMode::kPaper, sideslip::core::PriorMode::kMarginal}) {
    sideslip::host::RunOptions text;
    text.prior_mode = mode;
    const auto text_rows = sideslip::host::run_estimator(v, d.samples<double>(), text);
    sideslip::host::EcuRunOptions can;
    can.prior_mode = mode;
    const auto r = sideslip::host::run_ecu_offline(v, frames, can, 0);
    const auto match = sideslip::host::match_rows_to_dataset(r.rows, d);
    std::vector<double> bt;
    std::vector<double> bc;
    std::vector<double> truth;
    std::size_t missing = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (match[k] < 0) {
        ++missing;
        continue;
      }
      bt.push_back(text_rows[k].beta_rad);
      bc.push_back(r.rows[static_cast<std::size_t>(match[k])].estimate.beta_rad);
      truth.push_back(d.beta_true_rad[k]);
    }
    EXPECT_LE(missing, 3U);  // E2E start-up: the first frames validate the counters
    const double rmse_text = 57.29577951308232 * sideslip::host::rms_error(bt, truth, 0, bt.size());
    const double rmse_can = 57.29577951308232 * sideslip::host::rms_error(bc, truth, 0, bc.size());
    EXPECT_LE(std::abs(rmse_text - rmse_can), 0.01);
    RecordProperty(
        mode == sideslip::core::PriorMode::kPaper ? "paper_diff_deg" : "marginal_diff_deg",
        std::to_string(rmse_can - rmse_text));
  }
}

}  // namespace
