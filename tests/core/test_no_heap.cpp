// Proves the estimators never touch the heap: global operator new/delete and
// malloc/calloc/realloc/free are replaced by counting versions, and counting
// is on while every estimator is constructed and stepped through the whole
// Stanford lap (or a synthetic drive when the lap is absent).
//
// Not built under the sanitizers, which own these symbols themselves.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "counting_allocator.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "sideslip/core/sideslip.hpp"
#include "sideslip/firmware/ecu_app.hpp"
#include "test_support.hpp"

namespace {

using namespace sideslip::core;  // NOLINT(google-build-using-namespace)

std::vector<Sample<double>> drive() {
  if (std::filesystem::exists(sideslip::test::stanford_dir() / "t.txt")) {
    return sideslip::host::load_dataset(sideslip::test::stanford_dir()).samples<double>();
  }
  if (sideslip::test::in_ci()) ADD_FAILURE() << "Stanford data missing under CI=true";
  return sideslip::test::synthetic_drive(20000);
}

template <typename Scalar>
long count_allocations(const std::vector<Sample<Scalar>>& s, std::vector<BatchCell<Scalar>>* cells,
                       std::vector<Estimate<Scalar>>* est) {
  g_allocations = 0;
  g_counting = true;
  Scalar sink = 0;
  {
    FixedLagSmoother<Scalar, 5> paper;
    FixedLagSmoother<Scalar, 5> marginal;
    LinearKalmanFilter<Scalar> kf;
    BatchSmoother<Scalar> batch;
    auto cp = sideslip::test::ferrari_config<Scalar>(PriorMode::kPaper);
    auto cm = sideslip::test::ferrari_config<Scalar>(PriorMode::kMarginal);
    if (paper.configure(cp) != kStatusOk || marginal.configure(cm) != kStatusOk ||
        kf.configure(cm, KalmanConfig<Scalar>{}) != kStatusOk || batch.configure(cm) != kStatusOk) {
      g_counting = false;
      ADD_FAILURE() << "configure failed";
      return -1;
    }
    for (const Sample<Scalar>& x : s) {
      sink += paper.step(x).window_start.state.beta_rad;
      sink += marginal.step(x).newest.state.beta_rad;
      sink += kf.step(x).estimate.state.beta_rad;
    }
    batch.solve(s.data(), s.size(), cells->data(), cells->size(), est->data(), nullptr);
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

TEST(NoHeap, CountingAllocatorSeesAllocations) {
  // The counter itself must work, or the zero below would prove nothing.
  EXPECT_GE(vector_allocations_counted(), 2);
}

TEST(NoHeap, EveryEstimatorStepsTheWholeLapWithoutAllocating) {
  const std::vector<Sample<double>> sd = drive();
  const std::vector<Sample<float>> sf = sideslip::test::to_float(sd);
  std::vector<BatchCell<double>> cd(sd.size());
  std::vector<Estimate<double>> ed(sd.size());
  std::vector<BatchCell<float>> cf(sf.size());
  std::vector<Estimate<float>> ef(sf.size());
  EXPECT_EQ(count_allocations(sd, &cd, &ed), 0);
  EXPECT_EQ(count_allocations(sf, &cf, &ef), 0);
}

// The CAN path the ECU runs: E2E check, decoding, sample assembly, the step and
// encoding of the output frame, over the converted lap.
template <typename Scalar>
long count_ecu_allocations(const std::vector<sideslip::canlog::LogFrame>& frames) {
  using App = sideslip::firmware::EcuApplication<Scalar, 5>;
  static App app;  // static storage; configure() below resets it and must not allocate
  sideslip::firmware::EcuConfig<Scalar> cfg;
  cfg.estimator = sideslip::test::ferrari_config<Scalar>(PriorMode::kMarginal);
  std::uint32_t outputs = 0;
  g_allocations = 0;
  g_counting = true;
  const Status st = app.configure(cfg);
  for (const auto& f : frames) {
    sideslip::hal::CanFrame out;
    while (app.on_timer(f.timed.timestamp_us, &out)) ++outputs;
    if (app.on_frame(f.timed.frame, f.timed.timestamp_us, &out)) ++outputs;
  }
  g_counting = false;
  EXPECT_EQ(st, kStatusOk);
  EXPECT_GT(outputs, frames.size() / 5);
  return g_allocations.load();
}

TEST(NoHeap, DecodingAssemblyAndTheEcuStepDoNotAllocate) {
  sideslip::host::Dataset d;
  if (std::filesystem::exists(sideslip::test::stanford_dir() / "t.txt")) {
    d = sideslip::host::load_dataset(sideslip::test::stanford_dir());
  } else {
    if (sideslip::test::in_ci()) ADD_FAILURE() << "Stanford data missing under CI=true";
    const auto s = sideslip::test::synthetic_drive(20000);
    for (std::size_t k = 0; k < s.size(); ++k) {
      d.t_s.push_back(0.01 * static_cast<double>(k));
      d.speed_mps.push_back(s[k].speed_mps);
      d.steering_angle_rad.push_back(s[k].steering_angle_rad);
      d.lateral_accel_mps2.push_back(s[k].lateral_accel_mps2);
      d.yaw_rate_radps.push_back(s[k].yaw_rate_radps);
    }
  }
  const auto vehicle = sideslip::host::load_vehicle_file(
      std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm.toml");
  const auto frames = sideslip::host::convert_to_frames(d, vehicle);
  EXPECT_EQ(count_ecu_allocations<double>(frames), 0);
  EXPECT_EQ(count_ecu_allocations<float>(frames), 0);
}

}  // namespace
