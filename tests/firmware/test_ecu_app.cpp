// The ECU application on frames: the CAN path reproduces the text path, E2E
// faults are rejected and counted without touching the estimate, a silent
// input turns the status degraded and recovers, and convert writes what the
// DBC promises.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "../core/test_support.hpp"
#include "host/can_drive.hpp"
#include "host/metrics.hpp"
#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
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

// The receivers' E2E policy comes from dbc/sideslip.dbc through the generated codec: each
// receiver's config is the message's generated constants, and those are the DBC's attributes
// (E2EMaxDeltaCounter 2, E2EMinOkFrames 2, E2ETimeoutCycles 3, E2EMaxErrorsWhileValid 2; data
// IDs and DLCs of the BO_ lines), written out here by hand.
TEST(EcuApp, E2ePolicyComesFromTheDbc) {
  namespace bus = sideslip::bus;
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
    EXPECT_EQ(c.max_errors_while_valid, 2U) << static_cast<int>(w.input);
    EXPECT_EQ(c.timeout_us, w.timeout_us) << static_cast<int>(w.input);
  }
  bus::for_each_input_message([&](auto message) {
    using M = decltype(message);
    const sideslip::hal::E2eConfig& c = app.e2e(static_cast<InputSignal>(M::kInput)).config();
    EXPECT_EQ(c.max_delta_counter, M::kE2eMaxDeltaCounter) << M::kName;
    EXPECT_EQ(c.min_ok_frames, M::kE2eMinOkFrames) << M::kName;
    EXPECT_EQ(c.max_errors_while_valid, M::kE2eMaxErrorsWhileValid) << M::kName;
    EXPECT_EQ(c.timeout_us,
              static_cast<std::int64_t>(M::kE2eTimeoutCycles * M::kCycleTimeMs) * 1000)
        << M::kName;
  });
}

// One input message's life on the cycle grid: per ECU step, whether that input was stale,
// whether a frame of its message arrived since the previous step, and the ECU's timeout count.
struct GridRun {
  std::vector<bool> stale;
  std::vector<bool> arrived;
  std::vector<std::uint32_t> timeouts;
  sideslip::firmware::EcuCounters counters{};
  std::uint32_t receiver_timeouts{0};  // the message's receiver's own count
};

template <typename Drop>
GridRun run_grid(const std::vector<LogFrame>& frames, std::uint32_t id,
                 sideslip::firmware::InputSignal input, Drop drop) {
  sideslip::firmware::EcuConfig<double> cfg;
  cfg.estimator = ferrari().estimator;
  auto app = std::make_unique<sideslip::firmware::EcuApplication<double, 5>>();
  EXPECT_EQ(app->configure(cfg), sideslip::core::kStatusOk);
  GridRun g;
  bool arrived = false;
  std::size_t n = 0;  // frames of the message so far (dropped ones included)
  for (const LogFrame& f : frames) {
    const bool mine = f.timed.frame.id == id;
    if (mine && drop(n++)) continue;
    arrived = arrived || mine;
    sideslip::hal::CanFrame out;
    sideslip::firmware::EcuStep<double> step;
    if (app->on_frame(f.timed.frame, f.timed.timestamp_us, &out, &step)) {
      g.timeouts.push_back(app->counters().e2e_timeouts);
      g.stale.push_back((step.input.stale_mask & sideslip::firmware::signal_bit(input)) != 0U);
      g.arrived.push_back(arrived);
      arrived = false;
    }
  }
  g.counters = app->counters();
  g.receiver_timeouts = app->e2e(input).counters().timeout;
  return g;
}

// A silent input message times out on the cycle grid while it is silent (the receivers are
// polled every cycle; before, the ECU never polled, so no timeout was ever seen and the frames
// after a gap only counted as initializing), and its input turns stale 3 of its cycles after
// its last frame. The 20 ms speed message is dropped for one second (frames 100..149).
TEST(EcuApp, SilentInputMessageTimesOutAndTurnsStaleOnTheCycleGrid) {
  namespace bus = sideslip::bus;
  using sideslip::firmware::InputSignal;
  const auto frames = sideslip::host::convert_to_frames(synthetic_dataset(600), ferrari());
  const GridRun clean = run_grid(frames, bus::EscVehicleSpeed::kId, InputSignal::kSpeed,
                                 [](std::size_t) { return false; });
  EXPECT_EQ(clean.counters.e2e_timeouts, 0U);
  EXPECT_EQ(std::count(clean.stale.begin() + 5, clean.stale.end(), true), 0);
  const GridRun gap = run_grid(frames, bus::EscVehicleSpeed::kId, InputSignal::kSpeed,
                               [](std::size_t n) { return n >= 100 && n < 150; });
  EXPECT_EQ(gap.counters.e2e_timeouts, 1U);
  EXPECT_EQ(gap.receiver_timeouts, 1U);
  ASSERT_EQ(gap.timeouts.size(), clean.timeouts.size());
  // The steps of the gap: the last one with a speed frame before it, the first stale one, the
  // first with the timeout counted, and the first with a speed frame again.
  std::size_t last = 0;
  for (std::size_t k = 0; k < gap.timeouts.size() && gap.timeouts[k] == 0U; ++k) {
    if (gap.arrived[k]) last = k;
  }
  std::size_t first_stale = last;
  while (first_stale < gap.stale.size() && !gap.stale[first_stale]) ++first_stale;
  std::size_t first_timeout = last;
  while (first_timeout < gap.timeouts.size() && gap.timeouts[first_timeout] == 0U) ++first_timeout;
  std::size_t back = last + 1;
  while (back < gap.arrived.size() && !gap.arrived[back]) ++back;
  // Stale once 60 ms old (age >= limit): the 6th 10-ms step after the frame's. Timed out once
  // more than 60 ms passed without new data: the 7th. Both long before the speed is back.
  EXPECT_EQ(first_stale - last, 6U);
  EXPECT_EQ(first_timeout - last, 7U);
  EXPECT_GT(back - last, 90U);
  // After the timeout the message re-validates as at start-up (hal/e2e.hpp): the first frame
  // becomes the counter reference, then min_ok_frames (2) good ones: two more initializing
  // frames than in the clean run.
  EXPECT_EQ(gap.counters.rejected_initializing, clean.counters.rejected_initializing + 2U);
}

// A short gap of a 10 ms message (hal/e2e.hpp's state machine, max_delta_counter 2,
// min_ok_frames 2, timeout 30 ms; staleness 30 ms). Last good a_y frame at step k:
//  - 2 lost frames: the frame of step k+3 comes after a 30 ms gap, not more than the timeout,
//    with a counter jump of 3 > 2 (rejected); k+4's re-validates (initializing, rejected); k+5's
//    is used. No timeout; stale at k+3 and k+4 (ages 30, 40 ms): 2 steps.
//  - 3 lost frames: the frame of step k+4 finds a 40 ms gap before that cycle's poll does: one
//    timeout (the ECU counts it as the receiver does), then it is the new counter reference
//    (initializing), k+5's re-validates (initializing), k+6's is used. Stale at k+3..k+5: 3 steps.
TEST(EcuApp, ShortGapOfATenMillisecondMessage) {
  namespace bus = sideslip::bus;
  using sideslip::firmware::InputSignal;
  const auto frames = sideslip::host::convert_to_frames(synthetic_dataset(400), ferrari());
  const GridRun clean = run_grid(frames, bus::EscLateralAccel::kId, InputSignal::kLateralAccel,
                                 [](std::size_t) { return false; });
  for (const std::size_t lost : {2U, 3U}) {
    SCOPED_TRACE(lost);
    const GridRun g = run_grid(frames, bus::EscLateralAccel::kId, InputSignal::kLateralAccel,
                               [lost](std::size_t n) { return n >= 200 && n < 200 + lost; });
    const bool timeout = lost == 3U;
    EXPECT_EQ(g.counters.e2e_timeouts, timeout ? 1U : 0U);
    EXPECT_EQ(g.receiver_timeouts, g.counters.e2e_timeouts);
    EXPECT_EQ(g.counters.rejected_counter_jump,
              clean.counters.rejected_counter_jump + (timeout ? 0U : 1U));
    EXPECT_EQ(g.counters.rejected_initializing,
              clean.counters.rejected_initializing + (timeout ? 2U : 1U));
    EXPECT_EQ(std::count(g.stale.begin() + 5, g.stale.end(), true), timeout ? 3 : 2);
  }
}

// A message first heard well after start-up (the speed message's first 10 frames, 200 ms, are
// missing) has no gap to time out: no timeout episode, neither in the ECU nor in its receiver.
TEST(EcuApp, LateFirstMessageIsNotATimeout) {
  namespace bus = sideslip::bus;
  using sideslip::firmware::InputSignal;
  const auto frames = sideslip::host::convert_to_frames(synthetic_dataset(400), ferrari());
  const GridRun g = run_grid(frames, bus::EscVehicleSpeed::kId, InputSignal::kSpeed,
                             [](std::size_t n) { return n < 10; });
  EXPECT_EQ(g.counters.e2e_timeouts, 0U);
  EXPECT_EQ(g.receiver_timeouts, 0U);
  EXPECT_GT(std::count(g.stale.begin(), g.stale.begin() + 20, true), 10);  // stale until heard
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
    // Both with the consistency monitor (the host's default, the ECU's smoother).
    const auto on_bus_inputs = sideslip::host::run_estimator(v, r.samples, text);
    ASSERT_EQ(on_bus_inputs.size(), r.rows.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      ASSERT_EQ(r.rows[i].estimate.beta_rad, on_bus_inputs[i].beta_rad) << "step " << i;
      ASSERT_EQ(r.rows[i].estimate.beta_sigma_rad, on_bus_inputs[i].beta_sigma_rad) << "step " << i;
      ASSERT_EQ(r.rows[i].estimate.status, on_bus_inputs[i].status) << "step " << i;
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

// The blend as the application's estimator (firmware/ecu_estimator.hpp): the same cycle (the
// same samples as the default app's), each step's output the core blend's own on that sample,
// bit for bit, the transmitted angle that estimate at the DBC's resolution, and a lag or a
// monitor window it cannot hold refused with the field named.
TEST(EcuApp, BlendEstimatorStepsTheCoreBlendAndTransmitsItsLagZeroEstimate) {
  namespace core = sideslip::core;
  namespace fw = sideslip::firmware;
  namespace bus = sideslip::bus;
  using Blend = fw::BlendEcuEstimator<double, 5, 8, core::kLinearMonitorCapacity>;
  using BlendApp = fw::EcuApplication<double, 5, fw::NoStepMarkers, Blend>;
  const auto frames = sideslip::host::convert_to_frames(synthetic_dataset(600), ferrari());
  fw::EcuConfig<double> cfg;
  cfg.estimator = ferrari().estimator;
  fw::BlendEcuOptions<double> options;
  options.saturating.gauss_newton_iterations = 1;
  auto app = std::make_unique<BlendApp>();
  auto plain = std::make_unique<fw::EcuApplication<double, 5>>();
  auto reference = std::make_unique<core::KalmanSaturatingBlend<double, 5>>();
  ASSERT_EQ(app->configure(cfg, options), core::kStatusOk);
  ASSERT_EQ(plain->configure(cfg), core::kStatusOk);
  ASSERT_EQ(reference->configure(cfg.estimator, options.kalman, options.saturating, options.blend),
            core::kStatusOk);
  std::size_t steps = 0;
  std::size_t fused = 0;
  for (const LogFrame& f : frames) {
    sideslip::hal::CanFrame out;
    sideslip::hal::CanFrame plain_out;
    fw::EcuStep<double> step;
    fw::EcuStep<double> plain_step;
    const bool sent = app->on_frame(f.timed.frame, f.timed.timestamp_us, &out, &step);
    const bool plain_sent =
        plain->on_frame(f.timed.frame, f.timed.timestamp_us, &plain_out, &plain_step);
    ASSERT_EQ(sent, plain_sent);
    if (!sent) continue;
    ++steps;
    // The application's bus logic is the estimator's independent: the same sample.
    ASSERT_EQ(std::memcmp(&step.input.sample, &plain_step.input.sample, sizeof step.input.sample),
              0);
    const core::BlendOutput<double> want = reference->step(step.input.sample);
    ASSERT_EQ(step.smoother.status, want.status) << "step " << steps;
    ASSERT_EQ(step.smoother.newest.state.beta_rad, want.estimate.state.beta_rad);
    ASSERT_EQ(step.smoother.newest.state.yaw_rate_radps, want.estimate.state.yaw_rate_radps);
    ASSERT_EQ(step.smoother.newest.beta_sigma_rad, want.estimate.beta_sigma_rad);
    if (step.state == fw::EstimateState::kNotUsable) continue;  // its signals say invalid
    ++fused;
    bus::SseSideslipEstimate::Values<double> v;
    ASSERT_EQ(bus::SseSideslipEstimate::decode(out, &v), sideslip::hal::DecodeStatus::kOk);
    EXPECT_NEAR(v.sideslip_angle_deg, want.estimate.state.beta_rad * 180.0 / M_PI, 0.0005 + 1e-9);
  }
  EXPECT_GT(steps, 500U);
  EXPECT_GT(fused, 400U);  // the comparison of transmitted angles is not vacuous

  fw::EcuConfig<double> lagged = cfg;
  lagged.output_lag = 1;  // the blend has no window: lag 0 only
  EXPECT_EQ(app->configure(lagged, options), core::kStatusInvalidConfig);
  fw::BlendEcuOptions<double> long_window = options;
  long_window.kalman.monitor.nis_window_samples = core::kLinearMonitorCapacity + 1;
  EXPECT_EQ(app->configure(cfg, long_window), core::kStatusInvalidConfig);
  ASSERT_NE(app->estimator().check().bad_field, nullptr);
  EXPECT_STREQ(app->estimator().check().bad_field, "nis_window_samples");
  long_window = options;
  long_window.saturating.monitor.nis_window_samples = core::kLinearMonitorCapacity + 1;
  EXPECT_EQ(app->configure(cfg, long_window), core::kStatusInvalidConfig);
  EXPECT_STREQ(app->estimator().check().bad_field, "nis_window_samples");
  // The core's default blend (rings of 400 cells) holds that window.
  EXPECT_EQ(reference->configure(cfg.estimator, long_window.kalman, long_window.saturating,
                                 long_window.blend),
            core::kStatusOk);
}

// `estimate --log --estimator blend`: the application runs the blend on the samples it assembles
// (as sideslip-ecu-blend.elf), and every row is the host's blend (run_estimator: another
// instantiation, rings of 400 cells, window capacity 10) on those samples, bit for bit, in double
// and in float; the transmitted frames carry its beta at the DBC's resolution.
TEST(EcuApp, BlendOnALogIsTheBlendOnTheSamplesItAssembled) {
  namespace host = sideslip::host;
  namespace bus = sideslip::bus;
  const VehicleFile v = host::load_vehicle_file(std::filesystem::path(SIDESLIP_SOURCE_DIR) /
                                                "vehicles/ferrari_250lm_nonlinear.toml");
  const auto frames = host::convert_to_frames(synthetic_dataset(800), v);
  for (const bool use_float : {false, true}) {
    host::RunOptions ro = host::saturating_run(v, false, 0, host::kEcuWindow);
    ro.kind = host::EstimatorKind::kBlend;
    ro.use_float = use_float;
    ro = host::with_file_settings(v, ro);
    host::EcuRunOptions o;
    o.use_float = use_float;
    o.blend = ro;
    const host::EcuRunResult r = host::run_ecu_offline(v, frames, o);
    const std::vector<host::EstimateRow> want = host::run_estimator(v, r.samples, ro);
    ASSERT_EQ(want.size(), r.rows.size());
    ASSERT_EQ(r.output_frames.size(), r.rows.size());
    std::size_t usable = 0;
    for (std::size_t k = 0; k < want.size(); ++k) {
      const host::EstimateRow& got = r.rows[k].estimate;
      ASSERT_EQ(got.beta_rad, want[k].beta_rad) << "row " << k << (use_float ? " float" : "");
      ASSERT_EQ(got.yaw_rate_radps, want[k].yaw_rate_radps) << "row " << k;
      ASSERT_EQ(got.beta_sigma_rad, want[k].beta_sigma_rad) << "row " << k;
      ASSERT_EQ(got.status, want[k].status) << "row " << k;
      if (r.rows[k].estimate_state ==
          static_cast<std::uint8_t>(sideslip::firmware::EstimateState::kNotUsable)) {
        continue;
      }
      ++usable;
      bus::SseSideslipEstimate::Values<double> fv;
      ASSERT_EQ(bus::SseSideslipEstimate::decode(r.output_frames[k].timed.frame, &fv),
                sideslip::hal::DecodeStatus::kOk);
      EXPECT_NEAR(fv.sideslip_angle_deg, want[k].beta_rad * 180.0 / M_PI, 0.0005 + 1e-6);
    }
    EXPECT_GT(usable, 600U);
  }
}

}  // namespace
