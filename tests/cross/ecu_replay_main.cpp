// Cross-built replay (aarch64 / armv7 Linux under qemu-user): the firmware's replay loop
// (firmware/baremetal/replay.hpp) over the embedded 60 s excerpt, output frames as candump
// lines on stdout, for the bit-exact diff against the x86-64 host (tests/cross/CMakeLists.txt).
// With "others": instead the digests of the ECU's unquantised output and of the estimators it
// does not run, stepped on the same samples (firmware/baremetal/other_estimators.hpp), printed as
// the bare-metal step-cost image prints them, for the diff against
// tests/cross/expected/other_estimators_{float,double}.txt. With "blend": the application with
// the blend as its estimator (firmware/baremetal/ecu_blend.hpp), its Gauss-Newton iterations and
// the digest of its unquantised output printed as sideslip-ecu-blend.elf prints them, for the diff
// against tests/cross/expected/ecu_blend_{float,double}.txt.
// Usage: ecu_replay float|double [others|blend]
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>

#include "ecu_blend.hpp"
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

void write_stdout(const char* s) {
  std::fputs(s, stdout);
}

template <typename Scalar>
int replay_frames(const char* name) {
  const sideslip::baremetal::ReplayResult r = sideslip::baremetal::replay<Scalar>(write_stdout, 0);
  std::fprintf(stderr, "ecu_replay %s: %u frames, %u output frames\n", name,
               static_cast<unsigned>(r.frames), static_cast<unsigned>(r.outputs));
  if (std::fflush(stdout) != 0) return 1;
  return r.configured && r.outputs > 0 ? 0 : 1;
}

template <typename Scalar>
int replay_others() {
  auto others = std::make_unique<sideslip::baremetal::OtherEstimators<Scalar>>();
  if (!others->configure(sideslip::baremetal::replay_config<Scalar>().estimator)) return 1;
  const sideslip::baremetal::ReplayResult r = sideslip::baremetal::replay<Scalar>(
      [](const char*) {}, 0,
      [&](const sideslip::firmware::EcuStep<Scalar>& step) { others->on_ecu_step(step); });
  if (!r.configured) return 1;
  others->report([](const char* label, std::uint32_t v) {
    std::printf("%s%u\n", label, static_cast<unsigned>(v));
  });
  if (std::fflush(stdout) != 0) return 1;
  return others->steps() > 0 ? 0 : 1;
}

template <typename Scalar>
int replay_blend() {
  namespace bm = sideslip::baremetal;
  bm::OutputDigest digest;
  sideslip::firmware::BlendEcuOptions<Scalar> options;
  if (!bm::replay_blend_options<Scalar>(bm::kEcuBlendIterations, &options)) {
    std::fprintf(stderr, "ecu_replay: the vehicle file states tables the blend does not carry\n");
    return 1;
  }
  const bm::ReplayResult r = bm::replay<Scalar, bm::EcuBlendEstimator<Scalar>>(
      [](const char*) {}, 0,
      [&](const sideslip::firmware::EcuStep<Scalar>& step) {
        digest.add(step.smoother.newest, step.smoother.status);
      },
      options);
  if (!r.configured || r.outputs == 0U) return 1;
  std::printf("ecu-blend: gauss-newton iterations %d\necu-blend: blend digest %u\n",
              bm::kEcuBlendIterations, static_cast<unsigned>(digest.value()));
  return std::fflush(stdout) != 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  const bool use_float = argc >= 2 && std::strcmp(argv[1], "float") == 0;
  const bool others = argc == 3 && std::strcmp(argv[2], "others") == 0;
  const bool blend = argc == 3 && std::strcmp(argv[2], "blend") == 0;
  if (argc < 2 || argc > 3 || (argc == 3 && !others && !blend) ||
      (!use_float && std::strcmp(argv[1], "double") != 0)) {
    std::fprintf(stderr, "usage: %s float|double [others|blend]\n", argv[0]);
    return 2;
  }
  if (others) return use_float ? replay_others<float>() : replay_others<double>();
  if (blend) return use_float ? replay_blend<float>() : replay_blend<double>();
  return use_float ? replay_frames<float>(argv[1]) : replay_frames<double>(argv[1]);
}
