// Cross-built (aarch64 / armv7 Linux under qemu-user): the estimators the ECU does not run
// (firmware/baremetal/other_estimators.hpp) on the samples of the firmware's replay loop over
// the embedded 60 s excerpt; prints their steps and output digests as the bare-metal step-cost
// image does, for the diff against tests/cross/expected/other_estimators_{float,double}.txt.
// Usage: other_estimators_replay float|double
#include <cstdio>
#include <cstring>
#include <memory>

#include "other_estimators.hpp"
#include "replay.hpp"

extern "C" {
// The budget markers are a bare-metal matter; here they only have to exist.
void sideslip_mark_frame_begin() {}
void sideslip_mark_frame_end() {}
void sideslip_mark_cycle_end() {}
void sideslip_mark_step_begin() {}
void sideslip_mark_step_end() {}
}

namespace {

template <typename Scalar>
int run() {
  auto others = std::make_unique<sideslip::baremetal::OtherEstimators<Scalar>>();
  const auto cfg = sideslip::baremetal::replay_config<Scalar>();
  if (!others->configure(cfg.estimator, 3)) return 1;  // the image's default iterations
  const sideslip::baremetal::ReplayResult r = sideslip::baremetal::replay<Scalar>(
      [](const char*) {}, 0,
      [&](const sideslip::firmware::EcuStep<Scalar>& step) {
        others->step(step.input.sample);
        others->record_ecu(step.smoother.newest, step.smoother.status);
      });
  if (!r.configured) return 1;
  std::printf("step-cost: estimator steps %u\n", static_cast<unsigned>(others->steps()));
  std::printf("other-estimators: fgls digest %u\n", static_cast<unsigned>(others->ecu_digest()));
  std::printf("other-estimators: kf digest %u\n", static_cast<unsigned>(others->kalman_digest()));
  std::printf("other-estimators: nonlinear digest %u\n",
              static_cast<unsigned>(others->saturating_digest()));
  std::printf("other-estimators: blend digest %u\n", static_cast<unsigned>(others->blend_digest()));
  if (std::fflush(stdout) != 0) return 1;
  return others->steps() > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const bool use_float = argc == 2 && std::strcmp(argv[1], "float") == 0;
  if (argc != 2 || (!use_float && std::strcmp(argv[1], "double") != 0)) {
    std::fprintf(stderr, "usage: %s float|double\n", argv[0]);
    return 2;
  }
  return use_float ? run<float>() : run<double>();
}
