// The ECU application on frames: the CAN path reproduces the text path, E2E
// faults are rejected and counted without touching the estimate, a silent
// input turns the status degraded and recovers, and convert writes what the
// DBC promises.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "../core/test_support.hpp"
#include "host/can_drive.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/firmware/ecu_app.hpp"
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

// Every E2E verdict that rejects a frame lands in its own counter: a timeout or a bad E2E
// configuration is not "initializing" (the verdicts of hal/e2e.hpp, one by one).
TEST(EcuApp, EachE2eRejectionHasItsOwnCounter) {
  using sideslip::firmware::EcuCounters;
  using sideslip::hal::E2eStatus;
  struct Case {
    E2eStatus status;
    std::uint32_t EcuCounters::*counter;
  };
  const Case cases[] = {
      {E2eStatus::crc_error, &EcuCounters::rejected_crc},
      {E2eStatus::counter_repeated, &EcuCounters::rejected_counter_repeated},
      {E2eStatus::counter_jump, &EcuCounters::rejected_counter_jump},
      {E2eStatus::wrong_length, &EcuCounters::rejected_length},
      {E2eStatus::initializing, &EcuCounters::rejected_initializing},
      {E2eStatus::timeout, &EcuCounters::rejected_timeout},
      {E2eStatus::config_error, &EcuCounters::rejected_e2e_config},
  };
  const auto total = [](const EcuCounters& c) {
    return c.rejected_crc + c.rejected_counter_repeated + c.rejected_counter_jump +
           c.rejected_length + c.rejected_initializing + c.rejected_timeout + c.rejected_e2e_config;
  };
  for (const Case& k : cases) {
    EcuCounters c;
    EXPECT_TRUE(sideslip::firmware::count_e2e_rejection(k.status, &c));
    EXPECT_EQ(c.*k.counter, 1U) << static_cast<int>(k.status);
    EXPECT_EQ(total(c), 1U) << static_cast<int>(k.status);
  }
  EcuCounters c;
  EXPECT_FALSE(sideslip::firmware::count_e2e_rejection(E2eStatus::ok, &c));
  EXPECT_EQ(total(c), 0U);
}

// The receivers' E2E policy and the staleness limits come from dbc/sideslip.dbc through the
// generated codec (attributes E2EMaxDeltaCounter 2, E2EMinOkFrames 2, E2ETimeoutCycles 3,
// InputStaleCycles 3; data IDs and DLCs of the BO_ lines), not from firmware literals.
TEST(EcuApp, E2ePolicyComesFromTheDbc) {
  using sideslip::firmware::InputSignal;
  struct Want {
    InputSignal input;
    std::uint16_t data_id;
    std::uint8_t length;
    std::int64_t timeout_us;  // 3 cycles of the message
  };
  const Want want[] = {{InputSignal::kYawRate, 2608, 8, 30000},
                       {InputSignal::kLateralAccel, 2609, 8, 30000},
                       {InputSignal::kSteeringAngle, 2610, 8, 30000},
                       {InputSignal::kSpeed, 2611, 4, 60000}};
  sideslip::firmware::EcuConfig<double> cfg;
  cfg.estimator = ferrari().estimator;
  sideslip::firmware::EcuApplication<double, 5> app;
  ASSERT_EQ(app.configure(cfg), sideslip::core::kStatusOk);
  for (const Want& w : want) {
    const sideslip::hal::E2eConfig& c = app.e2e(w.input).config();
    EXPECT_EQ(c.data_id, w.data_id) << static_cast<int>(w.input);
    EXPECT_EQ(c.length, w.length) << static_cast<int>(w.input);
    EXPECT_EQ(c.max_delta_counter, 2U) << static_cast<int>(w.input);
    EXPECT_EQ(c.min_ok_frames, 2U) << static_cast<int>(w.input);
    EXPECT_EQ(c.timeout_us, w.timeout_us) << static_cast<int>(w.input);
  }
}

// A silent input message times out on the cycle grid while it is silent (the receivers are
// polled every cycle; before, the ECU never polled, so no timeout was ever seen and the frames
// after a gap only counted as initializing), and its input turns stale 3 of its cycles after
// its last frame. The 20 ms speed message is dropped for one second.
TEST(EcuApp, SilentInputMessageTimesOutAndTurnsStaleOnTheCycleGrid) {
  namespace bus = sideslip::bus;
  using sideslip::firmware::InputSignal;
  const auto clean = sideslip::host::convert_to_frames(synthetic_dataset(600), ferrari());
  const std::int64_t gap_from_us = clean.front().timed.timestamp_us + 2000000;
  const std::int64_t gap_to_us = gap_from_us + 1000000;
  sideslip::firmware::EcuConfig<double> cfg;
  cfg.estimator = ferrari().estimator;
  const auto drive = [&](bool gap, std::vector<std::uint32_t>* timeouts,
                         std::vector<bool>* speed_stale, std::vector<bool>* speed_arrived) {
    auto app = std::make_unique<sideslip::firmware::EcuApplication<double, 5>>();
    EXPECT_EQ(app->configure(cfg), sideslip::core::kStatusOk);
    bool arrived = false;
    for (const LogFrame& f : clean) {
      const std::int64_t t = f.timed.timestamp_us;
      const bool speed = f.timed.frame.id == bus::EscVehicleSpeed::kId;
      if (gap && speed && t >= gap_from_us && t < gap_to_us) continue;
      arrived = arrived || speed;
      sideslip::hal::CanFrame out;
      sideslip::firmware::EcuStep<double> step;
      if (app->on_frame(f.timed.frame, t, &out, &step)) {
        timeouts->push_back(app->counters().e2e_timeouts);
        speed_stale->push_back(
            (step.input.stale_mask & sideslip::firmware::signal_bit(InputSignal::kSpeed)) != 0U);
        speed_arrived->push_back(arrived);
        arrived = false;
      }
    }
    EXPECT_EQ(app->counters().e2e_timeouts, app->e2e(InputSignal::kSpeed).counters().timeout);
    return app->counters();
  };
  std::vector<std::uint32_t> t_clean;
  std::vector<bool> stale_clean;
  std::vector<bool> arrived_clean;
  const auto c_clean = drive(false, &t_clean, &stale_clean, &arrived_clean);
  EXPECT_EQ(c_clean.e2e_timeouts, 0U);
  EXPECT_EQ(std::count(stale_clean.begin() + 5, stale_clean.end(), true), 0);

  std::vector<std::uint32_t> t_gap;
  std::vector<bool> stale_gap;
  std::vector<bool> arrived_gap;
  const auto c_gap = drive(true, &t_gap, &stale_gap, &arrived_gap);
  EXPECT_EQ(c_gap.e2e_timeouts, 1U);
  ASSERT_EQ(t_gap.size(), t_clean.size());
  // The steps of the gap: the last one with a speed frame before it, the first stale one, the
  // first with the timeout counted, and the first with a speed frame again.
  std::size_t last = 0;
  for (std::size_t k = 0; k < t_gap.size() && t_gap[k] == 0U; ++k) {
    if (arrived_gap[k]) last = k;
  }
  std::size_t first_stale = last;
  while (first_stale < stale_gap.size() && !stale_gap[first_stale]) ++first_stale;
  std::size_t first_timeout = last;
  while (first_timeout < t_gap.size() && t_gap[first_timeout] == 0U) ++first_timeout;
  std::size_t back = last + 1;
  while (back < arrived_gap.size() && !arrived_gap[back]) ++back;
  // Stale once 60 ms old (age >= limit): the 6th 10-ms step after the frame's. Timed out once
  // more than 60 ms passed without new data: the 7th. Both long before the speed is back.
  EXPECT_EQ(first_stale - last, 6U);
  EXPECT_EQ(first_timeout - last, 7U);
  EXPECT_GT(back - last, 90U);
  EXPECT_EQ(c_gap.rejected_timeout, 0U);  // on_frame itself never reports a timeout
  // After the timeout the message re-validates as at start-up (hal/e2e.hpp): the first frame
  // becomes the counter reference, then min_ok_frames (2) good ones: two more initializing
  // frames than in the clean run.
  EXPECT_EQ(c_gap.rejected_initializing, c_clean.rejected_initializing + 2U);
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

// The CAN path against the text path, per sample, in two parts whose bounds come from the
// DBC layout: (1) every input the ECU assembled from the frames is the text drive's value within
// half a raw step of its signal (factor in bus units, converted to SI; the 20 ms speed message
// holds its value for two cycles); (2) the ECU's estimate equals the host estimator run on those
// assembled inputs (the same code in double: bit for bit). So the two paths differ only by the
// bus's quantisation of the inputs, sample by sample.
TEST(EcuApp, CanPathMatchesTextPathOnTheStanfordLap) {
  SIDESLIP_REQUIRE_STANFORD();
  namespace bus = sideslip::bus;
  const Dataset d = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  const VehicleFile v = ferrari();
  const auto frames = sideslip::host::convert_to_frames(d, v);
  const double ratio = v.estimator.vehicle.steering_ratio;
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  // Half a raw step in SI, with a relative 1e-12 for the unit conversions.
  const auto half_lsb = [](double step_si, double value) {
    return 0.5 * step_si + 1e-12 * std::abs(value);
  };
  const double yaw_step = bus::EscYawRate::kYawRate.factor * kDeg;    // rad/s
  const double ay_step = bus::EscLateralAccel::kLateralAccel.factor;  // m/s^2
  const double steer_step = bus::SasSteeringAngle::kSteeringAngle.factor * kDeg / ratio;
  const double speed_step = bus::EscVehicleSpeed::kVehicleSpeed.factor / 3.6;  // m/s
  const auto speed_every = static_cast<std::size_t>(
      std::llround(bus::EscVehicleSpeed::kCycleTimeMs * 1e-3 / v.estimator.sample_period_s));
  ASSERT_GE(speed_every, 1U);
  for (const auto mode :
       {sideslip::core::PriorMode::kPaper, sideslip::core::PriorMode::kMarginal}) {
    sideslip::host::EcuRunOptions can;
    can.prior_mode = mode;
    const auto r = sideslip::host::run_ecu_offline(v, frames, can, 0);
    ASSERT_EQ(r.samples.size(), r.rows.size());
    const auto match = sideslip::host::match_rows_to_dataset(r.rows, d);
    std::size_t missing = 0;
    std::size_t compared = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (match[k] < 0) {
        ++missing;
        continue;
      }
      const auto& in = r.samples[static_cast<std::size_t>(match[k])];
      if (r.rows[static_cast<std::size_t>(match[k])].stale_mask != 0U) continue;  // start-up
      const std::size_t ks = k - k % speed_every;
      ASSERT_LE(std::abs(in.yaw_rate_radps - d.yaw_rate_radps[k]),
                half_lsb(yaw_step, d.yaw_rate_radps[k]))
          << "sample " << k;
      ASSERT_LE(std::abs(in.lateral_accel_mps2 - d.lateral_accel_mps2[k]),
                half_lsb(ay_step, d.lateral_accel_mps2[k]))
          << "sample " << k;
      ASSERT_LE(std::abs(in.steering_angle_rad - d.steering_angle_rad[k]),
                half_lsb(steer_step, d.steering_angle_rad[k]))
          << "sample " << k;
      ASSERT_LE(std::abs(in.speed_mps - d.speed_mps[ks]), half_lsb(speed_step, d.speed_mps[ks]))
          << "sample " << k;
      ++compared;
    }
    EXPECT_LE(missing, 3U);  // E2E start-up: the first frames validate the counters
    EXPECT_GE(compared + 10U, d.size());

    sideslip::host::RunOptions text;
    text.prior_mode = mode;
    text.lag = can.lag;
    const auto on_bus_inputs = sideslip::host::run_estimator(v, r.samples, text);
    ASSERT_EQ(on_bus_inputs.size(), r.rows.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      ASSERT_EQ(r.rows[i].estimate.beta_rad, on_bus_inputs[i].beta_rad) << "step " << i;
      ASSERT_EQ(r.rows[i].estimate.beta_sigma_rad, on_bus_inputs[i].beta_sigma_rad) << "step " << i;
    }
    // For the record: how far the bus quantisation moves the estimate from the text path's.
    const auto text_rows = sideslip::host::run_estimator(v, d.samples<double>(), text);
    for (std::size_t k = 0; k < d.size(); ++k) {
      if (match[k] >= 0) {
        worst =
            std::max(worst, std::abs(text_rows[k].beta_rad -
                                     r.rows[static_cast<std::size_t>(match[k])].estimate.beta_rad));
      }
    }
    RecordProperty(
        mode == sideslip::core::PriorMode::kPaper ? "paper_max_diff_deg" : "marginal_max_diff_deg",
        std::to_string(worst / kDeg));
  }
}

}  // namespace
