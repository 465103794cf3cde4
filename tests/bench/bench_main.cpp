// Benchmark suite (issue "Benchmarks: cost per update, batch scaling and
// memory, side by side with the obvious alternatives"). Run it through
// scripts/run-benchmarks, which writes BENCHMARKS.json and regenerates the
// tables of BENCHMARKS.md from it.
//
// Extra flags (removed before Google Benchmark sees argv):
//   --sideslip_max_n=N   largest batch size (default 1e7; --quick uses 1e5)
// Inputs: the Stanford 250 LM lap (SIDESLIP_STANFORD_DIR, overridable by the
// environment variable of the same name), cycled; when it is missing,
// synthetic_drive(55001), and the context entry "data_source" says so.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "canlog/candump.hpp"
#include "canlog/log_stream.hpp"
#include "canlog/vector_log.hpp"
#include "dense_window.hpp"
#include "host/can_drive.hpp"
#include "host/dataset.hpp"
#include "host/input_map.hpp"
#include "host/vehicle_file.hpp"
#include "reference_candump.hpp"
#include "sideslip/core/model_blend.hpp"
#include "sideslip/core/nonlinear_smoother.hpp"
#include "sideslip/core/sideslip.hpp"
#include "sideslip/firmware/ecu_app.hpp"
#include "sparse_batch.hpp"
#include "step_stack.hpp"
#include "test_support.hpp"

namespace {

using sideslip::bench::DenseWindowSolver;
using sideslip::core::PriorMode;
namespace core = sideslip::core;
namespace test = sideslip::test;

std::vector<core::Sample<double>> g_lap_d;  // one lap (or the synthetic drive)
std::vector<core::Sample<float>> g_lap_f;
std::vector<core::Sample<double>> g_long_d;  // the lap repeated to the largest N
std::vector<core::Sample<float>> g_long_f;

template <typename S>
const std::vector<core::Sample<S>>& lap();
template <>
const std::vector<core::Sample<double>>& lap<double>() {
  return g_lap_d;
}
template <>
const std::vector<core::Sample<float>>& lap<float>() {
  return g_lap_f;
}
template <typename S>
const std::vector<core::Sample<S>>& long_drive();
template <>
const std::vector<core::Sample<double>>& long_drive<double>() {
  return g_long_d;
}
template <>
const std::vector<core::Sample<float>>& long_drive<float>() {
  return g_long_f;
}

template <typename S>
const char* scalar_name() {
  return sizeof(S) == sizeof(float) ? "float" : "double";
}
const char* mode_name(PriorMode m) {
  return m == PriorMode::kPaper ? "paper" : "marginal";
}

// ---- Per-step benchmarks -------------------------------------------------------

// The fixed-lag rows measure the smoother the ECU runs, with its consistency monitor (the
// step whose instructions and FP operations scripts/firmware-budget counts on the M4F);
// Monitored = false: the paper's plain smoother (FixedLagSmootherWithoutMonitor).
template <typename S, std::size_t M, PriorMode Mode, bool Monitored = true>
void bm_fixed_lag_step(benchmark::State& st) {
  const auto& in = lap<S>();
  std::conditional_t<Monitored, core::FixedLagSmoother<S, M>,
                     core::FixedLagSmootherWithoutMonitor<S, M>>
      sm;
  if (sm.configure(test::ferrari_config<S>(Mode)) != core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::size_t i = 0;
  for (; i < M; ++i) sm.step(in[i]);  // time full windows only
  for (auto _ : st) {
    const core::SmootherOutput<S> out = sm.step(in[i]);
    benchmark::DoNotOptimize(out);
    if (++i == in.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

template <bool kDynamic, bool kSigma>
void bm_dense_window(benchmark::State& st) {
  const auto& in = lap<double>();
  DenseWindowSolver<double, 5, kDynamic> dense;
  dense.configure(test::ferrari_config<double>(PriorMode::kPaper));
  std::size_t i = 0;
  for (; i < 5; ++i) dense.step(in[i], kSigma);
  for (auto _ : st) {
    const sideslip::bench::DenseOutput<double> out = dense.step(in[i], kSigma);
    benchmark::DoNotOptimize(out);
    if (++i == in.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

// Monitored = false: the paper's baseline filter (its consistency monitor off); true: the filter
// as the CLI ships it, with the monitor.
template <typename S, bool Monitored>
void bm_kalman_step(benchmark::State& st) {
  const auto& in = lap<S>();
  core::LinearKalmanFilter<S> kf;
  core::KalmanConfig<S> kc;
  kc.monitor.enabled = Monitored;
  if (kf.configure(test::ferrari_config<S>(PriorMode::kMarginal), kc) != core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::size_t i = 0;
  kf.step(in[i++]);
  for (auto _ : st) {
    const core::KalmanOutput<S> out = kf.step(in[i]);
    benchmark::DoNotOptimize(out);
    if (++i == in.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

// The saturating-tyre smoother at lag 0 (Gauss-Newton, its default 3 iterations) and the blend
// of it with the Kalman filter (core/model_blend.hpp), with the Ferrari's mu of 1.2
// (vehicles/ferrari_250lm_nonlinear.toml).
template <typename S>
core::SaturatingConfig<S> ferrari_saturating() {
  core::SaturatingConfig<S> sc;
  sc.front_mu = S(1.2);
  sc.rear_mu = S(1.2);
  return sc;
}

template <typename S>
void bm_saturating_step(benchmark::State& st) {
  const auto& in = lap<S>();
  auto s = std::make_unique<core::SaturatingFixedLagSmoother<S, 5>>();
  if (s->configure(test::ferrari_config<S>(PriorMode::kMarginal), ferrari_saturating<S>()) !=
      core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::size_t i = 0;
  for (auto _ : st) {
    const auto out = s->step(in[i]);
    benchmark::DoNotOptimize(out);
    if (++i == in.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

template <typename S>
void bm_blend_step(benchmark::State& st) {
  const auto& in = lap<S>();
  auto b = std::make_unique<core::KalmanSaturatingBlend<S, 5>>();
  if (b->configure(test::ferrari_config<S>(PriorMode::kMarginal), core::KalmanConfig<S>{},
                   ferrari_saturating<S>(), core::BlendConfig<S>{}) != core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::size_t i = 0;
  for (auto _ : st) {
    const core::BlendOutput<S> out = b->step(in[i]);
    benchmark::DoNotOptimize(out);
    if (++i == in.size()) i = 0;
  }
  st.SetItemsProcessed(st.iterations());
}

// ---- Batch ---------------------------------------------------------------------

template <typename S>
void bm_batch(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const bool want_sigma = st.range(1) != 0;
  const auto& in = long_drive<S>();
  core::BatchSmoother<S> batch;
  if (batch.configure(test::ferrari_config<S>(PriorMode::kMarginal)) != core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::vector<core::BatchCell<S>> cells(n);
  std::vector<core::Estimate<S>> est(n);
  for (auto _ : st) {
    const core::BatchResult<S> res =
        batch.solve(in.data(), n, cells.data(), n, est.data(), nullptr, want_sigma);
    benchmark::DoNotOptimize(res);
    benchmark::ClobberMemory();
  }
  st.counters["samples"] = static_cast<double>(n);
  st.counters["cell_bytes_per_sample"] = static_cast<double>(sizeof(core::BatchCell<S>));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
}

// The lap repeated, generated sample by sample: the streaming batch never sees an N-sized
// input array.
template <typename S>
struct LapSource {
  const core::Sample<S>* lap;
  std::size_t size;
  std::size_t i{0};
  core::Sample<S> operator()() {
    const core::Sample<S> s = lap[i];
    if (++i == size) i = 0;
    return s;
  }
};

template <typename S>
void bm_batch_streaming(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const bool want_sigma = st.range(1) != 0;
  core::BatchSmoother<S> batch;
  if (batch.configure(test::ferrari_config<S>(PriorMode::kMarginal)) != core::kStatusOk) {
    st.SkipWithError("configure failed");
    return;
  }
  std::vector<core::BatchCell<S>> cells(n);
  std::vector<core::Estimate<S>> est(n);
  for (auto _ : st) {
    const core::BatchResult<S> res =
        batch.solve_streaming(LapSource<S>{lap<S>().data(), lap<S>().size()}, n, cells.data(), n,
                              est.data(), nullptr, want_sigma);
    benchmark::DoNotOptimize(res);
    benchmark::ClobberMemory();
  }
  st.counters["samples"] = static_cast<double>(n);
  // Everything stored per sample: the cell and the output estimate (no input array).
  st.counters["bytes_per_sample"] =
      static_cast<double>(sizeof(core::BatchCell<S>) + sizeof(core::Estimate<S>));
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
}

template <typename Ordering>
void bm_ldlt_factor_solve(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  std::vector<Eigen::Triplet<double>> triplets;
  sideslip::bench::SparseSystem sys;
  sideslip::bench::assemble_sparse(test::ferrari_config<double>(PriorMode::kMarginal),
                                   g_long_d.data(), n, &triplets, &sys);
  triplets = {};
  if (!sys.ok) {
    st.SkipWithError("a sample could not be fused; the sparse system would not match the batch");
    return;
  }
  for (auto _ : st) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Ordering> ldlt;
    ldlt.compute(sys.h);
    const Eigen::VectorXd x = ldlt.solve(sys.g);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  st.counters["samples"] = static_cast<double>(n);
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
}

void bm_ldlt_assembly(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  const auto cfg = test::ferrari_config<double>(PriorMode::kMarginal);
  std::vector<Eigen::Triplet<double>> triplets;
  sideslip::bench::SparseSystem sys;
  for (auto _ : st) {
    sideslip::bench::assemble_sparse(cfg, g_long_d.data(), n, &triplets, &sys);
    benchmark::DoNotOptimize(sys.h.valuePtr());
    benchmark::ClobberMemory();
  }
  st.counters["samples"] = static_cast<double>(n);
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
}

// ---- The whole host pipeline: candump log -> decode -> samples -> estimate ----------

struct PipelineData {
  std::vector<sideslip::canlog::LogFrame> frames;  // the converted lap
  std::string text;                                // the same as candump text
  std::string asc;                                 // the same as Vector ASC text
  std::size_t samples{0};
};

const PipelineData& pipeline_data() {
  static const PipelineData d = [] {
    PipelineData p;
    const char* env = std::getenv("SIDESLIP_STANFORD_DIR");
    const std::filesystem::path dir = env != nullptr ? env : SIDESLIP_STANFORD_DIR;
    sideslip::host::Dataset ds;
    if (std::filesystem::exists(dir / "t.txt")) {
      ds = sideslip::host::load_dataset(dir);
    } else {  // synthetic drive of the same length (the data source is in the context)
      const auto s = test::synthetic_drive(55001);
      for (std::size_t k = 0; k < s.size(); ++k) {
        ds.t_s.push_back(0.01 * static_cast<double>(k));
        ds.speed_mps.push_back(s[k].speed_mps);
        ds.steering_angle_rad.push_back(s[k].steering_angle_rad);
        ds.lateral_accel_mps2.push_back(s[k].lateral_accel_mps2);
        ds.yaw_rate_radps.push_back(s[k].yaw_rate_radps);
      }
    }
    const auto vehicle = sideslip::host::load_vehicle_file(
        std::filesystem::path(SIDESLIP_SOURCE_DIR) / "vehicles/ferrari_250lm.toml");
    p.frames = sideslip::host::convert_to_frames(ds, vehicle);
    std::ostringstream os;
    sideslip::canlog::write_candump(os, p.frames);
    p.text = os.str();
    std::ostringstream as;
    sideslip::canlog::write_asc(as, p.frames);
    p.asc = as.str();
    p.samples = ds.size();
    return p;
  }();
  return d;
}

// The firmware application fed one frame (with its time) at a time.
struct PipelineRun {
  using App = sideslip::firmware::EcuApplication<double, 5>;
  App* app;
  std::uint32_t outputs{0};
  void feed(const sideslip::hal::TimedCanFrame& f) {
    sideslip::hal::CanFrame out;
    while (app->on_timer(f.timestamp_us, &out)) ++outputs;
    if (app->on_frame(f.frame, f.timestamp_us, &out)) ++outputs;
  }
};

enum class PipelineSource { kFrames, kText, kAscText, kAscScanner, kAscStream };

template <PipelineSource kSource>
void bm_pipeline(benchmark::State& st) {
  const PipelineData& d = pipeline_data();
  static PipelineRun::App app;
  sideslip::firmware::EcuConfig<double> cfg;
  cfg.estimator = test::ferrari_config<double>(PriorMode::kPaper);
  for (auto _ : st) {
    app.configure(cfg);
    PipelineRun run{&app};
    if (kSource == PipelineSource::kFrames) {
      for (const auto& f : d.frames) run.feed(f.timed);
    } else if (kSource == PipelineSource::kText) {
      // parsed as the text streams by: no frame is stored
      sideslip::canlog::CandumpScanner scanner(d.text, "lap.log");
      sideslip::canlog::LogFrameView f;
      while (scanner.next(&f)) run.feed(f.timed);
    } else if (kSource == PipelineSource::kAscStream) {
      // what `sideslip estimate --log lap.asc` does: canlog::LogStream parses the text on its
      // reader thread while this thread runs the application (wall time: two threads)
      sideslip::canlog::LogStream stream(d.asc, "lap.asc");
      while (const std::vector<sideslip::hal::TimedCanFrame>* b = stream.next_batch()) {
        for (const sideslip::hal::TimedCanFrame& f : *b) run.feed(f);
      }
    } else if (kSource == PipelineSource::kAscScanner) {
      // the ASC text parsed as it streams by, as candump_text above: no frame is stored
      sideslip::canlog::AscScanner scanner(d.asc, "lap.asc");
      sideslip::canlog::LogFrameView f;
      while (scanner.next(&f)) run.feed(f.timed);
    } else {  // read_asc into records, then feed (`sideslip estimate --log --inputs` reads so)
      const auto r = sideslip::canlog::read_asc(d.asc, "lap.asc");
      for (const auto& f : r.frames) run.feed(f.timed);
    }
    benchmark::DoNotOptimize(run.outputs);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(d.samples));
  st.counters["samples_per_s"] = benchmark::Counter(static_cast<double>(d.samples),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

// Parsing alone, per line of the converted lap: the zero-copy scanner, read_candump into
// LogFrame records (what `sideslip estimate --log` does after reading the file), and the
// getline parser the scanner replaced (tests/canlog/reference_candump.hpp).
enum class ParseKind { kScanner, kReadCandump, kOldGetline, kReadAsc, kAscScanner };

template <ParseKind kKind>
void bm_parse_candump(benchmark::State& st) {
  const PipelineData& d = pipeline_data();
  const std::string& text =
      kKind == ParseKind::kReadAsc || kKind == ParseKind::kAscScanner ? d.asc : d.text;
  const auto lines = static_cast<std::int64_t>(std::count(text.begin(), text.end(), '\n'));
  for (auto _ : st) {
    std::uint64_t sum = 0;
    if (kKind == ParseKind::kScanner) {
      sideslip::canlog::CandumpScanner scanner(d.text, "lap.log");
      sideslip::canlog::LogFrameView f;
      while (scanner.next(&f)) sum += f.timed.frame.id + f.timed.frame.data[0];
    } else if (kKind == ParseKind::kReadCandump) {
      const auto r = sideslip::canlog::read_candump(std::string_view(d.text), "lap.log");
      sum = r.frames.size();
    } else if (kKind == ParseKind::kAscScanner) {
      sideslip::canlog::AscScanner scanner(d.asc, "lap.asc");
      sideslip::canlog::LogFrameView f;
      while (scanner.next(&f)) sum += f.timed.frame.id + f.timed.frame.data[0];
    } else if (kKind == ParseKind::kReadAsc) {
      sum = sideslip::canlog::read_asc(d.asc, "lap.asc").frames.size();
    } else {
      std::istringstream in(d.text);
      sum = sideslip::canlog::reference::read_all(in, "lap.log").frames.size();
    }
    benchmark::DoNotOptimize(sum);
  }
  st.counters["lines"] = static_cast<double>(lines);
  st.SetItemsProcessed(st.iterations() * lines);
}

// Decoding one frame to its estimator input (SI), per frame of the converted lap: the codec
// dbcgen generates from dbc/sideslip.dbc (what the ECU runs: decode + to_input) against the
// run-time input map (tests/tools/input_map/sideslip_self.toml, the same layout; what
// `sideslip estimate --inputs` runs: its CarLayout, find the frame's binding, car_decode_input).
// Both give the same bits (InputMap.SelfMapDecodesBitExactLikeTheGeneratedCodec); issue 13 asks the
// run-time path to cost at most 2x the generated one.
enum class DecodeKind { kGenerated, kRuntimeMap };

template <DecodeKind kKind>
void bm_decode_input(benchmark::State& st) {
  namespace h = sideslip::host;
  const PipelineData& d = pipeline_data();
  const std::filesystem::path src = SIDESLIP_SOURCE_DIR;
  static const h::InputMap map =
      h::load_input_map((src / "tests/tools/input_map/sideslip_self.toml").string(),
                        (src / "dbc/sideslip.dbc").string());
  constexpr double kRatio = 15.0;
  for (auto _ : st) {
    double sum = 0.0;
    std::size_t used = 0;
    for (const auto& lf : d.frames) {
      const sideslip::hal::CanFrame& f = lf.timed.frame;
      double si = 0.0;
      if constexpr (kKind == DecodeKind::kGenerated) {
        sideslip::bus::for_each_input_message([&](auto message) {
          using M = decltype(message);
          if (f.id != M::kId || f.extended) return;
          typename M::template Values<double> v;
          const sideslip::hal::DecodeStatus ds = M::decode(f, &v);
          if ((ds == sideslip::hal::DecodeStatus::kOk ||
               ds == sideslip::hal::DecodeStatus::kSignalNotOk) &&
              M::to_input(v, kRatio, &si)) {
            sum += si;
            ++used;
          }
        });
      } else {
        // As firmware::CarBusTranscoder runs it for `estimate --log --inputs`: the map's
        // CarLayout (built at run time from the DBC), car_decode_input per mapped input.
        const sideslip::firmware::CarLayout& layout = map.layout;
        for (std::size_t i = 0; i < layout.inputs.size(); ++i) {
          const sideslip::firmware::CarInputBinding& b = layout.inputs[i];
          if (f.id != b.message_id || f.extended != b.extended) continue;
          if (sideslip::firmware::car_decode_input(b, static_cast<sideslip::firmware::CarInput>(i),
                                                   f, kRatio, &si)) {
            sum += si;
            ++used;
          }
        }
      }
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(used);
  }
  st.counters["frames"] = static_cast<double>(d.frames.size());
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(d.frames.size()));
}

// ---- Registration ----------------------------------------------------------------

template <typename S, std::size_t M, PriorMode Mode, bool Monitored = true>
void register_fixed_lag(const std::string& prefix) {
  const std::string name =
      prefix + "/" + mode_name(Mode) + "/" + scalar_name<S>() + "/M:" + std::to_string(M);
  benchmark::RegisterBenchmark(name.c_str(), bm_fixed_lag_step<S, M, Mode, Monitored>)
      ->Unit(benchmark::kNanosecond);
}

template <std::size_t... Ms>
void register_window_sweep(std::index_sequence<Ms...> /*unused*/) {
  (register_fixed_lag<double, Ms + 2, PriorMode::kPaper>("window"), ...);
  (register_fixed_lag<double, Ms + 2, PriorMode::kMarginal>("window"), ...);
}

void register_all(std::int64_t max_n) {
  register_fixed_lag<double, 5, PriorMode::kPaper>("step/fixed_lag");
  register_fixed_lag<double, 5, PriorMode::kMarginal>("step/fixed_lag");
  register_fixed_lag<float, 5, PriorMode::kPaper>("step/fixed_lag");
  register_fixed_lag<float, 5, PriorMode::kMarginal>("step/fixed_lag");
  register_fixed_lag<double, 5, PriorMode::kPaper, false>("step/fixed_lag_plain");
  register_fixed_lag<double, 5, PriorMode::kMarginal, false>("step/fixed_lag_plain");
  benchmark::RegisterBenchmark("step/dense_llt_fixed/with_sigma/double",
                               bm_dense_window<false, true>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/dense_llt_fixed/solve_only/double",
                               bm_dense_window<false, false>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/dense_llt_dynamic/with_sigma/double",
                               bm_dense_window<true, true>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/dense_llt_dynamic/solve_only/double",
                               bm_dense_window<true, false>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/kalman/double", bm_kalman_step<double, false>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/kalman/float", bm_kalman_step<float, false>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/kalman_monitored/double", bm_kalman_step<double, true>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/saturating/double", bm_saturating_step<double>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/saturating/float", bm_saturating_step<float>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/blend/double", bm_blend_step<double>)
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("step/blend/float", bm_blend_step<float>)
      ->Unit(benchmark::kNanosecond);

  register_window_sweep(std::make_index_sequence<19>{});  // M = 2 .. 20

  benchmark::RegisterBenchmark("pipeline/frames_to_estimate/double",
                               bm_pipeline<PipelineSource::kFrames>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("pipeline/candump_text_to_estimate/double",
                               bm_pipeline<PipelineSource::kText>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("pipeline/asc_text_to_estimate/double",
                               bm_pipeline<PipelineSource::kAscText>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("pipeline/asc_scanner_to_estimate/double",
                               bm_pipeline<PipelineSource::kAscScanner>)
      ->Unit(benchmark::kMillisecond);
  // Two threads: the CPU time of this one would leave the reader's out, so wall time.
  benchmark::RegisterBenchmark("pipeline/asc_stream_to_estimate/double",
                               bm_pipeline<PipelineSource::kAscStream>)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark("parse/candump_scanner/lap", bm_parse_candump<ParseKind::kScanner>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("parse/read_candump_records/lap",
                               bm_parse_candump<ParseKind::kReadCandump>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("parse/old_getline_parser/lap",
                               bm_parse_candump<ParseKind::kOldGetline>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("parse/read_asc_records/lap", bm_parse_candump<ParseKind::kReadAsc>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("parse/asc_scanner/lap", bm_parse_candump<ParseKind::kAscScanner>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode/generated_codec/lap",
                               bm_decode_input<DecodeKind::kGenerated>)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("decode/input_map_runtime/lap",
                               bm_decode_input<DecodeKind::kRuntimeMap>)
      ->Unit(benchmark::kMillisecond);

  // Batch sizes 1e3 .. max_n. N = 1e7 runs one iteration per repetition, and
  // the Eigen rows only one repetition: a SimplicialLDLT of 1e7 samples takes
  // tens of seconds.
  const auto reg = [max_n](const std::string& name, auto fn, bool with_sigma_arg, int sigma) {
    for (std::int64_t n = 1000; n <= max_n; n *= 10) {
      auto* b = benchmark::RegisterBenchmark(name.c_str(), fn);
      if (with_sigma_arg) {
        b->Args({n, sigma})->ArgNames({"N", "sigma"});
      } else {
        b->Arg(n)->ArgNames({"N"});
      }
      b->Unit(benchmark::kMillisecond);
      if (n >= 10000000) {
        b->Iterations(1)->Repetitions(name.find("eigen") != std::string::npos ? 1 : 3);
      }
    }
  };
  reg("batch/core/with_sigma/double", bm_batch<double>, true, 1);
  reg("batch/core/no_sigma/double", bm_batch<double>, true, 0);
  reg("batch/core/with_sigma/float", bm_batch<float>, true, 1);
  reg("batch/core_streaming/with_sigma/double", bm_batch_streaming<double>, true, 1);
  reg("batch/core_streaming/no_sigma/double", bm_batch_streaming<double>, true, 0);
  reg("batch/eigen_ldlt_amd/factor_solve/double", bm_ldlt_factor_solve<Eigen::AMDOrdering<int>>,
      false, 0);
  reg("batch/eigen_ldlt_natural/factor_solve/double",
      bm_ldlt_factor_solve<Eigen::NaturalOrdering<int>>, false, 0);
  reg("batch/eigen_ldlt/assembly/double", bm_ldlt_assembly, false, 0);
}

// ---- Data, checks and memory figures (benchmark context) -------------------------

std::string load_inputs(std::size_t max_n) {
  const char* env = std::getenv("SIDESLIP_STANFORD_DIR");
  const std::filesystem::path dir = env != nullptr ? env : SIDESLIP_STANFORD_DIR;
  std::string source;
  if (std::filesystem::exists(dir / "t.txt")) {
    const sideslip::host::Dataset ds = sideslip::host::load_dataset(dir);
    g_lap_d = ds.samples<double>();
    g_lap_f = ds.samples<float>();
    source = "Stanford 250 LM lap, " + std::to_string(g_lap_d.size()) + " samples, " + dir.string();
  } else {
    g_lap_d = test::synthetic_drive(55001);
    g_lap_f.resize(g_lap_d.size());
    for (std::size_t k = 0; k < g_lap_d.size(); ++k) {
      g_lap_f[k].speed_mps = static_cast<float>(g_lap_d[k].speed_mps);
      g_lap_f[k].steering_angle_rad = static_cast<float>(g_lap_d[k].steering_angle_rad);
      g_lap_f[k].lateral_accel_mps2 = static_cast<float>(g_lap_d[k].lateral_accel_mps2);
      g_lap_f[k].yaw_rate_radps = static_cast<float>(g_lap_d[k].yaw_rate_radps);
    }
    source =
        "SYNTHETIC: Stanford lap missing at " + dir.string() + "; using synthetic_drive(55001)";
  }
  g_long_d.resize(max_n);
  g_long_f.resize(max_n);
  for (std::size_t k = 0; k < max_n; ++k) {
    g_long_d[k] = g_lap_d[k % g_lap_d.size()];
    g_long_f[k] = g_lap_f[k % g_lap_f.size()];
  }
  return source;
}

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

// The dense baseline must solve the same problem as the core's `paper` mode:
// largest |difference| of beta (newest and window start) and sigma over 20,000 steps.
double check_dense_against_core() {
  const auto cfg = test::ferrari_config<double>(PriorMode::kPaper);
  core::FixedLagSmootherWithoutMonitor<double, 5> sm;
  sm.configure(cfg);
  DenseWindowSolver<double, 5, false> dense;
  dense.configure(cfg);
  double worst = 0;
  const std::size_t n = std::min<std::size_t>(g_lap_d.size(), 20000);
  for (std::size_t k = 0; k < n; ++k) {
    const auto a = sm.step(g_lap_d[k]);
    const auto b = dense.step(g_lap_d[k], true);
    if (!b.solved) continue;
    worst = std::max(worst, std::fabs(a.newest.state.beta_rad - b.newest.state.beta_rad));
    worst =
        std::max(worst, std::fabs(a.window_start.state.beta_rad - b.window_start.state.beta_rad));
    worst = std::max(worst, std::fabs(a.newest.beta_sigma_rad - b.newest.beta_sigma_rad));
  }
  return worst;
}

// SimplicialLDLT on the assembled system against the core batch (N = 10,000).
double check_ldlt_against_batch() {
  const std::size_t n = std::min<std::size_t>(g_long_d.size(), 10000);
  const auto cfg = test::ferrari_config<double>(PriorMode::kMarginal);
  std::vector<Eigen::Triplet<double>> triplets;
  sideslip::bench::SparseSystem sys;
  sideslip::bench::assemble_sparse(cfg, g_long_d.data(), n, &triplets, &sys);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(sys.h);
  const Eigen::VectorXd x = ldlt.solve(sys.g);
  core::BatchSmoother<double> batch;
  batch.configure(cfg);
  std::vector<core::BatchCell<double>> cells(n);
  std::vector<core::Estimate<double>> est(n);
  batch.solve(g_long_d.data(), n, cells.data(), n, est.data(), nullptr, false);
  double worst = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<Eigen::Index>(2 * k);
    worst = std::max(worst, std::fabs(x(i) - est[k].state.beta_rad));
    worst = std::max(worst, std::fabs(x(i + 1) - est[k].state.yaw_rate_radps));
  }
  return worst;
}

// The streaming batch (lap generated on the fly) against solve() over the long drive: the
// number of estimate scalars whose bits differ (must be 0).
std::size_t check_streaming_against_batch() {
  const std::size_t n = std::min<std::size_t>(g_long_d.size(), 200000);
  core::BatchSmoother<double> batch;
  batch.configure(test::ferrari_config<double>(PriorMode::kMarginal));
  std::vector<core::BatchCell<double>> cells(n);
  std::vector<core::Estimate<double>> a(n);
  std::vector<core::Estimate<double>> b(n);
  batch.solve(g_long_d.data(), n, cells.data(), n, a.data(), nullptr, true);
  batch.solve_streaming(LapSource<double>{g_lap_d.data(), g_lap_d.size()}, n, cells.data(), n,
                        b.data(), nullptr, true);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < n; ++k) {
    differ += std::memcmp(&a[k].state.beta_rad, &b[k].state.beta_rad, sizeof(double)) != 0;
    differ +=
        std::memcmp(&a[k].state.yaw_rate_radps, &b[k].state.yaw_rate_radps, sizeof(double)) != 0;
    differ += std::memcmp(&a[k].beta_sigma_rad, &b[k].beta_sigma_rad, sizeof(double)) != 0;
  }
  return differ;
}

template <typename T>
void add_sizeof(const std::string& name) {
  benchmark::AddCustomContext("sizeof " + name, std::to_string(sizeof(T)));
}

void add_memory_context() {
  add_sizeof<core::FixedLagSmoother<double, 5>>("FixedLagSmoother<double, 5>");
  add_sizeof<core::FixedLagSmootherWithoutMonitor<double, 5>>(
      "FixedLagSmootherWithoutMonitor<double, 5>");
  add_sizeof<core::FixedLagSmoother<float, 5>>("FixedLagSmoother<float, 5>");
  add_sizeof<core::FixedLagSmoother<double, 2>>("FixedLagSmoother<double, 2>");
  add_sizeof<core::FixedLagSmoother<float, 2>>("FixedLagSmoother<float, 2>");
  add_sizeof<core::FixedLagSmoother<double, 10>>("FixedLagSmoother<double, 10>");
  add_sizeof<core::FixedLagSmoother<float, 10>>("FixedLagSmoother<float, 10>");
  add_sizeof<core::FixedLagSmoother<double, 20>>("FixedLagSmoother<double, 20>");
  add_sizeof<core::FixedLagSmoother<float, 20>>("FixedLagSmoother<float, 20>");
  add_sizeof<core::BatchSmoother<double>>("BatchSmoother<double>");
  add_sizeof<core::BatchSmoother<float>>("BatchSmoother<float>");
  add_sizeof<core::LinearKalmanFilter<double>>("LinearKalmanFilter<double>");
  add_sizeof<core::LinearKalmanFilter<float>>("LinearKalmanFilter<float>");
  add_sizeof<core::BatchCell<double>>("BatchCell<double>");
  add_sizeof<core::BatchCell<float>>("BatchCell<float>");
  add_sizeof<core::Sample<double>>("Sample<double>");
  add_sizeof<core::Sample<float>>("Sample<float>");
  add_sizeof<core::Estimate<double>>("Estimate<double>");
  add_sizeof<core::Estimate<float>>("Estimate<float>");
  add_sizeof<core::EstimatorConfig<double>>("EstimatorConfig<double>");
  add_sizeof<core::EstimatorConfig<float>>("EstimatorConfig<float>");
  add_sizeof<core::SmootherOutput<double>>("SmootherOutput<double>");
}

// Stack painting: each job steps its estimator through the first 2,000 lap
// samples on a painted thread stack; the empty job gives the thread's own use.
struct PaintJob {
  core::FixedLagSmoother<double, 5> fld;
  core::FixedLagSmoother<float, 5> flf;
  core::LinearKalmanFilter<double> kfd;
  int which{0};
};

void paint_empty(void* /*unused*/) {}

void paint_run(void* p) {
  auto* job = static_cast<PaintJob*>(p);
  const std::size_t n = std::min<std::size_t>(g_lap_d.size(), 2000);
  for (std::size_t k = 0; k < n; ++k) {
    if (job->which == 0)
      benchmark::DoNotOptimize(sideslip::bench::stack_step_fixed_lag_double(&job->fld, g_lap_d[k]));
    if (job->which == 1)
      benchmark::DoNotOptimize(sideslip::bench::stack_step_fixed_lag_float(&job->flf, g_lap_f[k]));
    if (job->which == 2)
      benchmark::DoNotOptimize(sideslip::bench::stack_step_kalman_double(&job->kfd, g_lap_d[k]));
  }
}

void add_stack_context() {
  constexpr std::size_t kStack = 256 * 1024;
  const std::size_t base = sideslip::bench::painted_stack_bytes(paint_empty, nullptr, kStack);
  benchmark::AddCustomContext("stack_painted thread baseline (bytes)", std::to_string(base));
  const char* names[] = {"FixedLagSmoother<double, 5>::step", "FixedLagSmoother<float, 5>::step",
                         "LinearKalmanFilter<double>::step"};
  for (int which = 0; which < 3; ++which) {
    PaintJob job;
    job.fld.configure(test::ferrari_config<double>(PriorMode::kPaper));
    job.flf.configure(test::ferrari_config<float>(PriorMode::kPaper));
    job.kfd.configure(test::ferrari_config<double>(PriorMode::kMarginal),
                      core::KalmanConfig<double>{});
    job.which = which;
    const std::size_t used = sideslip::bench::painted_stack_bytes(paint_run, &job, kStack);
    benchmark::AddCustomContext(std::string("stack_painted ") + names[which] + " (bytes)",
                                std::to_string(used > base ? used - base : 0));
  }
}

std::string cpu_model() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  std::string model;
  std::string family;
  std::string number;
  while (std::getline(f, line)) {
    auto value = [&line]() { return line.substr(line.find(':') + 2); };
    if (model.empty() && line.rfind("model name", 0) == 0) model = value();
    if (family.empty() && line.rfind("cpu family", 0) == 0) family = value();
    if (number.empty() && line.rfind("model\t", 0) == 0) number = value();
  }
  return model + " (family " + family + ", model " + number + ")";
}

}  // namespace

int main(int argc, char** argv) {
  std::int64_t max_n = 10000000;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const char* flag = "--sideslip_max_n=";
    if (std::strncmp(argv[i], flag, std::strlen(flag)) == 0) {
      max_n = std::atoll(argv[i] + std::strlen(flag));
    } else {
      args.push_back(argv[i]);
    }
  }
  if (max_n < 1000) {
    std::fprintf(stderr, "sideslip_bench: --sideslip_max_n must be >= 1000\n");
    return 2;
  }
  const std::string source = load_inputs(static_cast<std::size_t>(max_n));
  std::fprintf(stderr, "sideslip_bench: data: %s\n", source.c_str());
  benchmark::AddCustomContext("data_source", source);
  benchmark::AddCustomContext("compiler", "GCC " __VERSION__);
  benchmark::AddCustomContext("build_flags", SIDESLIP_BENCH_FLAGS);
  benchmark::AddCustomContext("cpu_model", cpu_model());
  benchmark::AddCustomContext("max_n", std::to_string(max_n));
  if (const char* cmd = std::getenv("SIDESLIP_BENCH_COMMAND")) {
    benchmark::AddCustomContext("command", cmd);
  }
  const double dense_diff = check_dense_against_core();
  const double ldlt_diff = check_ldlt_against_batch();
  benchmark::AddCustomContext("check dense LLT vs core paper mode, max |diff|",
                              fmt_double(dense_diff));
  benchmark::AddCustomContext("check SimplicialLDLT vs core batch, max |diff|",
                              fmt_double(ldlt_diff));
  const std::size_t streaming_differ = check_streaming_against_batch();
  benchmark::AddCustomContext("check streaming batch vs solve, scalars differing (N = 200,000)",
                              std::to_string(streaming_differ));
  if (streaming_differ != 0) {
    std::fprintf(stderr, "sideslip_bench: streaming batch differs from solve() in %zu values\n",
                 streaming_differ);
    return 1;
  }
  if (!(dense_diff < 1e-9) || !(ldlt_diff < 1e-9)) {
    std::fprintf(stderr, "sideslip_bench: baselines do not solve the same problem (%g, %g)\n",
                 dense_diff, ldlt_diff);
    return 1;
  }
  add_memory_context();
  add_stack_context();
  register_all(max_n);
  int bargc = static_cast<int>(args.size());
  benchmark::Initialize(&bargc, args.data());
  if (benchmark::ReportUnrecognizedArguments(bargc, args.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
