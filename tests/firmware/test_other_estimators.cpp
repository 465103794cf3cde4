// The estimators the ECU does not run (firmware/baremetal/other_estimators.hpp: Kalman filter,
// saturating smoother, blend; and the ECU's own fgls output, unquantised) on the samples the ECU
// application steps its smoother on, over the 60 s excerpt the cross builds embed: their output
// digests on this x86-64 host must equal the checked-in ones
// (tests/cross/expected/other_estimators_{float,double}.txt), which the bare-metal images (M4F
// float, M7 double) and the Linux cross builds print and are compared with as well. So every target
// computes the same bits for them, as for the ECU's frames.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "../core/test_support.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/vehicle_file.hpp"
#include "other_estimators.hpp"

namespace {

namespace host = sideslip::host;
namespace core = sideslip::core;

// The expected files are of the cross builds' excerpt: SIDESLIP_REPLAY_FRAMES's default
// (cmake/CrossReplay.cmake; a cross build configured with another count fails their diff).
constexpr std::size_t kExcerptFrames = 21000;

// "other-estimators: NAME digest N" and "step-cost: estimator steps N" lines of a target's output.
std::map<std::string, std::uint32_t> read_expected(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::map<std::string, std::uint32_t> m;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    std::string name;
    std::string what;
    std::uint32_t v = 0;
    ls >> tag >> name >> what >> v;
    if (tag == "other-estimators:" && what == "digest") m[name] = v;
    if (tag == "step-cost:" && name == "estimator" && what == "steps") m["steps"] = v;
  }
  return m;
}

template <typename Scalar>
void check_digests(const char* scalar_name) {
  const auto ds = host::load_dataset(sideslip::test::stanford_dir());
  const auto vehicle =
      host::load_vehicle_file(std::string(SIDESLIP_SOURCE_DIR) + "/vehicles/ferrari_250lm.toml");
  std::vector<sideslip::canlog::LogFrame> frames = host::convert_to_frames(ds, vehicle);
  ASSERT_GT(frames.size(), kExcerptFrames);
  frames.resize(kExcerptFrames);
  host::EcuRunOptions o;
  o.use_float = sizeof(Scalar) == sizeof(float);
  o.lag = 0;  // rows at lag 0: the application's own output of each step
  const host::EcuRunResult run = host::run_ecu_offline(vehicle, frames, o);
  ASSERT_EQ(run.rows.size(), run.samples.size());
  core::EstimatorConfig<Scalar> cfg = host::estimator_config_as<Scalar>(vehicle.estimator);
  cfg.prior_mode = core::PriorMode::kPaper;  // as replay_config (firmware/baremetal/replay.hpp)
  auto others = std::make_unique<sideslip::baremetal::OtherEstimators<Scalar>>();
  ASSERT_TRUE(others->configure(cfg));  // the image's default iterations
  // The blend image's estimator (ecu_blend.hpp: monitor rings of 100 cells, the adapter of
  // firmware/ecu_estimator.hpp) at 3 iterations, as OtherEstimators' blend, and at its own.
  namespace bm = sideslip::baremetal;
  using EcuBlend = bm::EcuBlendEstimator<Scalar>;
  auto blend3 = std::make_unique<EcuBlend>();
  auto blend_ecu = std::make_unique<EcuBlend>();
  ASSERT_EQ(blend3->configure(cfg, {}, bm::blend_options<Scalar>(3)), core::kStatusOk);
  ASSERT_EQ(blend_ecu->configure(cfg, {}, bm::blend_options<Scalar>(bm::kEcuBlendIterations)),
            core::kStatusOk);
  bm::OutputDigest digest3;
  bm::OutputDigest digest_ecu;
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    const core::Sample<double>& d = run.samples[i];
    core::Sample<Scalar> s;  // the ECU's own Scalar samples, widened exactly to double and back
    s.speed_mps = static_cast<Scalar>(d.speed_mps);
    s.steering_angle_rad = static_cast<Scalar>(d.steering_angle_rad);
    s.lateral_accel_mps2 = static_cast<Scalar>(d.lateral_accel_mps2);
    s.yaw_rate_radps = static_cast<Scalar>(d.yaw_rate_radps);
    others->step(s);
    const core::SmootherOutput<Scalar> b3 = blend3->step(s);
    digest3.add(b3.newest, b3.status);
    const core::SmootherOutput<Scalar> be = blend_ecu->step(s);
    digest_ecu.add(be.newest, be.status);
    const host::EstimateRow& row = run.rows[i].estimate;
    core::Estimate<Scalar> ecu;
    ecu.state.beta_rad = static_cast<Scalar>(row.beta_rad);
    ecu.state.yaw_rate_radps = static_cast<Scalar>(row.yaw_rate_radps);
    ecu.beta_sigma_rad = static_cast<Scalar>(row.beta_sigma_rad);
    others->record_ecu(ecu, row.status);
  }
  const std::string path = std::string(SIDESLIP_SOURCE_DIR) +
                           "/tests/cross/expected/other_estimators_" + scalar_name + ".txt";
  const auto expected = read_expected(path);
  ASSERT_EQ(expected.size(), 5U) << path;
  EXPECT_EQ(others->steps(), expected.at("steps"));
  EXPECT_EQ(others->ecu_digest(), expected.at("fgls")) << path;
  EXPECT_EQ(others->kalman_digest(), expected.at("kf")) << path;
  EXPECT_EQ(others->saturating_digest(), expected.at("nonlinear")) << path;
  EXPECT_EQ(others->blend_digest(), expected.at("blend")) << path;
  EXPECT_EQ(digest3.value(), expected.at("blend")) << "the blend image's estimator at 3 iterations";
  // The blend image's own output (baremetal.ecu_blend_bitexact_*): "ecu-blend: gauss-newton
  // iterations N" and "ecu-blend: blend digest N".
  const std::string ecu_path =
      std::string(SIDESLIP_SOURCE_DIR) + "/tests/cross/expected/ecu_blend_" + scalar_name + ".txt";
  std::ifstream in(ecu_path);
  ASSERT_TRUE(in.good()) << ecu_path;
  std::string iterations_line;
  std::string digest_line;
  std::getline(in, iterations_line);
  std::getline(in, digest_line);
  EXPECT_EQ(iterations_line,
            "ecu-blend: gauss-newton iterations " + std::to_string(bm::kEcuBlendIterations));
  EXPECT_EQ(digest_line, "ecu-blend: blend digest " + std::to_string(digest_ecu.value()))
      << ecu_path;
  // A test that could not fail if the iterations did not reach the step.
  if (bm::kEcuBlendIterations != 3) {
    EXPECT_NE(digest_ecu.value(), digest3.value());
  }
}

TEST(OtherEstimators, HostDigestsAreTheCheckedInOnesFloat) {
  SIDESLIP_REQUIRE_STANFORD();
  check_digests<float>("float");
}

TEST(OtherEstimators, HostDigestsAreTheCheckedInOnesDouble) {
  SIDESLIP_REQUIRE_STANFORD();
  check_digests<double>("double");
}

// The digest sees every bit: one ulp of beta on one step changes it.
TEST(OtherEstimators, DigestChangesWithOneUlp) {
  sideslip::baremetal::OutputDigest a;
  sideslip::baremetal::OutputDigest b;
  core::Estimate<float> e{};
  e.state.beta_rad = 0.01F;
  a.add(e, core::kStatusOk);
  e.state.beta_rad = std::nextafter(0.01F, 1.0F);
  b.add(e, core::kStatusOk);
  EXPECT_NE(a.value(), b.value());
  sideslip::baremetal::OutputDigest c;
  e.state.beta_rad = 0.01F;
  c.add(e, core::kStatusOk);
  EXPECT_EQ(a.value(), c.value());
}

}  // namespace
