// sideslip-ecu: the ECU application on a Linux CAN interface (SocketCAN).
//
// Receives the four input messages of dbc/sideslip.dbc, runs the portable
// firmware application (firmware/ecu_app.hpp) and transmits the estimate
// frame every cycle. Counters of received, rejected (by reason), stale and
// transmitted frames are printed at exit and on SIGUSR1. SIGINT/SIGTERM stop
// it cleanly. An interface that goes down or disappears is reported and
// re-opened when it returns. Built with a car layout (SIDESLIP_CAR_DBC /
// SIDESLIP_CAR_INPUT_MAP, cmake/CarLayout.cmake) it listens to that car's own messages instead and
// hands them to the application through firmware::CarBusEcu, exactly as `sideslip estimate --log
// --inputs` does offline. With --estimator blend the application runs the Kalman/saturating
// blend instead of the fixed-lag smoother, exactly as `sideslip estimate --log --estimator blend`
// does offline (and sideslip-ecu-blend.elf on bare metal).
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "host/cli_count.hpp"
#include "host/errors.hpp"
#include "host/run_estimators.hpp"
#include "host/saturating_settings.hpp"
#include "host/vehicle_file.hpp"
#include "sideslip/dbc/sideslip_dbc.hpp"
#include "sideslip/firmware/ecu_app.hpp"
#include "sideslip/hal/linux/socketcan_port.hpp"
#if defined(SIDESLIP_CAR_LAYOUT)
#include "sideslip/car/car_layout.hpp"
#include "sideslip/firmware/car_bus.hpp"
#endif

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_report = 0;

extern "C" void on_stop(int /*sig*/) {
  g_stop = 1;
}
extern "C" void on_report(int /*sig*/) {
  g_report = 1;
}

// Same time base as SO_TIMESTAMPNS (CLOCK_REALTIME), in microseconds.
std::int64_t now_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

// The ECU's two estimators (firmware/ecu_estimator.hpp): the fixed-lag smoother (the default),
// or with --estimator blend the Kalman/saturating blend as sideslip-ecu-blend.elf builds it (window
// 5, at most 8 Gauss-Newton iterations, monitor rings of 100 cells); its settings are those of
// `sideslip estimate --log --estimator blend` ([nonlinear], [tyre], [blend], --tyre-mu,
// --gn-iterations), not the image's fixed 1 iteration and tyre mu 1.0.
using FixedLagApp = sideslip::firmware::EcuApplication<double, 5>;
using BlendApp = sideslip::firmware::EcuApplication<
    double, 5, sideslip::firmware::NoStepMarkers,
    sideslip::firmware::BlendEcuEstimator<double, 5, 8, sideslip::core::kLinearMonitorCapacity>>;

// The bus the application listens on: the car's own layout compiled in, or dbc/sideslip.dbc.
template <typename App>
class BusFront {
 public:
  BusFront(double steering_ratio, double cycle_s)
#if defined(SIDESLIP_CAR_LAYOUT)
      : car_(&sideslip::car::kLayout, steering_ratio, cycle_s)
#endif
  {
    static_cast<void>(steering_ratio);
    static_cast<void>(cycle_s);
  }

  static const char* name() {
#if defined(SIDESLIP_CAR_LAYOUT)
    return sideslip::car::kLayoutName;
#else
    return "sideslip.dbc";
#endif
  }

  // Receive only the input messages.
  static void add_filters(sideslip::hal::socketcan::SocketCanConfig& pc) {
    namespace hal = sideslip::hal;
#if defined(SIDESLIP_CAR_LAYOUT)
    const sideslip::firmware::CarLayout& l = sideslip::car::kLayout;
    for (std::size_t i = 0; i < l.inputs.size(); ++i) {
      const sideslip::firmware::CarInputBinding& b = l.inputs[i];
      bool seen = false;  // one filter per message (ESP_02 carries two inputs)
      for (std::size_t k = 0; k < i; ++k) {
        seen =
            seen || (l.inputs[k].message_id == b.message_id && l.inputs[k].extended == b.extended);
      }
      if (!seen) {
        hal::socketcan::add_filter(pc, b.message_id,
                                   b.extended ? hal::kCanExtendedIdMask : hal::kCanStandardIdMask,
                                   b.extended);
      }
    }
#else
    namespace bus = sideslip::bus;
    for (std::uint32_t id : {bus::EscYawRate::kId, bus::EscLateralAccel::kId,
                             bus::SasSteeringAngle::kId, bus::EscVehicleSpeed::kId}) {
      hal::socketcan::add_filter(pc, id, hal::kCanStandardIdMask, false);
    }
#endif
  }

  template <typename Emit>
  void on_frame(App* app, const sideslip::hal::CanFrame& f, std::int64_t t_us, Emit&& emit) {
#if defined(SIDESLIP_CAR_LAYOUT)
    car_.on_frame(app, f, t_us, emit);
#else
    sideslip::hal::CanFrame out;
    while (app->on_timer(t_us, &out)) emit(out);
    if (app->on_frame(f, t_us, &out)) emit(out);
#endif
  }

  template <typename Emit>
  void on_timer(App* app, std::int64_t now, Emit&& emit) {
#if defined(SIDESLIP_CAR_LAYOUT)
    car_.on_timer(app, now, emit);
#else
    sideslip::hal::CanFrame out;
    while (app->on_timer(now, &out)) emit(out);
#endif
  }

 private:
#if defined(SIDESLIP_CAR_LAYOUT)
  sideslip::firmware::CarBusEcu<App> car_;
#endif
};

template <typename App>
void print_counters(const App& app, const sideslip::hal::socketcan::SocketCanPort& port,
                    std::uint32_t tx_failed) {
  const sideslip::firmware::EcuCounters& c = app.counters();
  const sideslip::hal::CanBusStatus b = port.bus_status();
  std::fprintf(stderr,
               "sideslip-ecu: counters: received %u, accepted %u, ignored_id %u, rejected: crc %u, "
               "counter_repeated %u, counter_jump %u, length %u, initializing %u, signal %u; "
               "e2e_timeouts %u, "
               "stale_signal_cycles %u, steps_without_trigger %u, transmitted %u, tx_failed %u, "
               "encode_saturated %u; bus: state %s, error_frames %u, rx_dropped %u\n",
               c.received, c.accepted, c.ignored_id, c.rejected_crc, c.rejected_counter_repeated,
               c.rejected_counter_jump, c.rejected_length, c.rejected_initializing,
               c.rejected_signal, c.e2e_timeouts, c.stale_signal_cycles, c.timer_steps,
               c.transmitted, tx_failed, c.encode_saturated, sideslip::hal::to_string(b.state),
               b.error_frames, b.rx_dropped);
}

struct Settings {
  std::string iface;
  std::string vehicle;
  std::string prior_mode = "marginal";
  std::string estimator = "fgls";
  std::optional<double> tyre_mu;
  std::optional<int> gauss_newton_iterations;
  std::size_t lag = 0;
  int rcvbuf_bytes = 64 << 20;
  int silence_ms = 100;
};

// The configured application on the SocketCAN interface until SIGINT/SIGTERM.
template <typename App>
int serve(App* app, const Settings& s, const sideslip::host::VehicleFile& vehicle) {
  const std::string& iface = s.iface;
  const std::string& prior_mode = s.prior_mode;
  const std::size_t lag = s.lag;
  sideslip::hal::socketcan::SocketCanConfig pc;
  pc.interface_name = iface.c_str();
  pc.receive_buffer_bytes = s.rcvbuf_bytes;
  BusFront<App>::add_filters(pc);
  BusFront<App> front(vehicle.estimator.vehicle.steering_ratio, vehicle.estimator.sample_period_s);
  sideslip::hal::socketcan::SocketCanPort port;
  const sideslip::hal::CanStatus os = port.open(pc);
  if (os != sideslip::hal::CanStatus::kOk && os != sideslip::hal::CanStatus::kInterfaceLost) {
    std::fprintf(stderr, "sideslip-ecu: error: cannot open %s: %s\n", iface.c_str(),
                 port.last_error());
    return 1;
  }
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_report);
  std::fprintf(stderr,
               "sideslip-ecu: running on %s (bus layout %s, estimator %s, prior mode %s, "
               "transmit lag %zu)\n",
               iface.c_str(), BusFront<App>::name(), s.estimator.c_str(),
               s.estimator == "blend" ? "- (fgls only)" : prior_mode.c_str(), lag);
  bool lost = os == sideslip::hal::CanStatus::kInterfaceLost;
  if (lost)
    std::fprintf(stderr, "sideslip-ecu: %s: interface lost: %s\n", iface.c_str(),
                 port.last_error());
  std::uint32_t tx_failed = 0;
  sideslip::hal::TimedCanFrame frames[64];
  auto send = [&](const sideslip::hal::CanFrame& out) {
    const sideslip::hal::CanStatus ts = port.transmit(out);
    if (ts != sideslip::hal::CanStatus::kOk) ++tx_failed;
  };
  while (g_stop == 0) {
    const sideslip::hal::CanReceiveResult r = port.receive(frames, 10);
    const bool now_lost = r.status == sideslip::hal::CanStatus::kInterfaceLost;
    if (now_lost != lost) {
      std::fprintf(
          stderr, "sideslip-ecu: %s: %s\n", iface.c_str(),
          now_lost ? "interface lost, re-opening when it returns" : "interface back, resumed");
      lost = now_lost;
    }
    for (std::size_t i = 0; i < r.count; ++i) {
      front.on_frame(app, frames[i].frame, frames[i].timestamp_us, send);
    }
    // The clock only matters when the bus is silent: never step by the clock
    // while frames are queued (a late ECU would otherwise invent cycles).
    if (r.count == 0) front.on_timer(app, now_us(), send);
    if (g_report != 0) {
      g_report = 0;
      print_counters(*app, port, tx_failed);
    }
  }
  print_counters(*app, port, tx_failed);
  return 0;
}

// A rejected configuration: exit 2 with the estimator's field, else the application's hint (its
// own checks: the lag, the cycle).
template <typename App>
int rejected(const App& app, const char* hint) {
  const sideslip::core::ParamCheck c = app.estimator().check();
  if (!c.ok()) {
    std::fprintf(stderr, "sideslip-ecu: error: configuration rejected: %s %s\n", c.bad_field,
                 c.reason);
  } else {
    std::fprintf(stderr, "sideslip-ecu: error: configuration rejected (%s)\n", hint);
  }
  return 2;
}

int run(const Settings& s) {
  namespace host = sideslip::host;
  const bool blend = s.estimator == "blend";
  host::VehicleFile vehicle;
  sideslip::firmware::BlendEcuOptions<double> blend_options;
  try {
    vehicle = host::load_vehicle_file(s.vehicle);
    if (blend) {
      // As `sideslip estimate --log --estimator blend`: [nonlinear]'s noise and settings, the
      // tyre mu of [tyre] or --tyre-mu, the file's [blend] weight and [monitor] band.
      vehicle = host::saturating_vehicle(vehicle);
      host::RunOptions ro = host::saturating_run(vehicle, false, 0, 5);
      ro.kind = host::EstimatorKind::kBlend;
      if (s.tyre_mu) ro.saturating.tyre_mu = s.tyre_mu;
      if (s.gauss_newton_iterations) {
        ro.saturating.gauss_newton_iterations = *s.gauss_newton_iterations;
      }
      ro = host::with_file_settings(vehicle, ro);
      blend_options = host::blend_options_for<double>(vehicle, ro);
    } else if (s.tyre_mu || s.gauss_newton_iterations) {
      throw host::InputError("options --tyre-mu / --gn-iterations: only with --estimator blend");
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sideslip-ecu: error: %s\n", e.what());
    return 2;
  }
  sideslip::firmware::EcuConfig<double> cfg;
  cfg.estimator = vehicle.estimator;
  cfg.estimator.prior_mode = s.prior_mode == "paper" ? sideslip::core::PriorMode::kPaper
                                                     : sideslip::core::PriorMode::kMarginal;
  cfg.output_lag = s.lag;
  // The file's sample period is the bus cycle, as `sideslip estimate --log` takes it.
  cfg.cycle_us = static_cast<std::int64_t>(std::llround(vehicle.estimator.sample_period_s * 1e6));
  host::apply_file_model_band(vehicle, &cfg.monitor);
  cfg.silence_timeout_us = static_cast<std::int64_t>(s.silence_ms) * 1000;
  if (blend) {
    auto app = std::make_unique<BlendApp>();
    if (app->configure(cfg, blend_options) != sideslip::core::kStatusOk) {
      return rejected(*app, "the blend transmits lag 0 only");
    }
    return serve(app.get(), s, vehicle);
  }
  auto app = std::make_unique<FixedLagApp>();
  if (app->configure(cfg) != sideslip::core::kStatusOk) {
    return rejected(*app, "--lag must be < 5");
  }
  return serve(app.get(), s, vehicle);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"sideslip-ecu: the sideslip estimator ECU on a SocketCAN interface"};
  Settings s;
  cli.add_option("--iface", s.iface, "CAN interface (e.g. can0, vcan0)")->required();
  cli.add_option("--vehicle", s.vehicle, "vehicle TOML file")->required();
  cli.add_option("--estimator", s.estimator,
                 "fgls (the fixed-lag smoother, default) | blend (Kalman filter + saturating "
                 "smoother, lag 0; needs a tyre mu: [tyre] or --tyre-mu)")
      ->check(CLI::IsMember({"fgls", "blend"}));
  cli.add_option("--tyre-mu", s.tyre_mu,
                 "with --estimator blend: the friction the saturating model believes (default "
                 "the vehicle file's [nonlinear] tyre_mu, else its [tyre] mu)")
      ->check(sideslip::host::finite_range(0.05, 3.0));  // as `sideslip estimate --tyre-mu`
  cli.add_option("--gn-iterations", s.gauss_newton_iterations,
                 "with --estimator blend: Gauss-Newton iterations of its saturating smoother per "
                 "step, 1..8 (default the vehicle file's [nonlinear], else 3; the M4F blend image "
                 "runs 1)")
      ->check(sideslip::host::decimal_count())
      ->check(CLI::Range(1, 8));
  cli.add_option("--prior-mode", s.prior_mode, "paper | marginal (fgls)")
      ->check(CLI::IsMember({"paper", "marginal"}));
  cli.add_option("--lag", s.lag, "transmit the estimate at this lag (0..4; the blend: 0)")
      ->check(sideslip::host::decimal_count());
  cli.add_option("--rcvbuf", s.rcvbuf_bytes,
                 "socket receive buffer, bytes (bursts at replay --max)")
      ->check(sideslip::host::decimal_count());
  cli.add_option("--silence-timeout-ms", s.silence_ms,
                 "no input frame for this long: keep stepping by the clock, inputs stale")
      ->check(sideslip::host::decimal_count())
      ->check(CLI::Range(1, 60000));
  sideslip::host::check_numeric_options(cli);  // no empty values, no hexadecimal numbers
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a bad option or value is a configuration it cannot run: 2, as the
    // sideslip CLI (CLI11's own codes, 100 and up, say nothing to a launcher script).
    return cli.exit(e) == 0 ? 0 : 2;
  }
  return run(s);
}
