// sideslip replay: send a CAN log (candump, Vector ASC or BLF) to a CAN interface with the
// log's own timing (or N times faster, or as fast as possible). Linux SocketCAN only.
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "canlog/candump.hpp"
#include "canlog/vector_log.hpp"
#include "host/errors.hpp"
#include "sideslip/commands.hpp"
#include "sideslip/hal/linux/socketcan_port.hpp"

namespace sideslip::cli {

namespace {
struct ReplayArgs {
  std::string log;
  std::string iface;
  double speed = 1.0;
  bool max = false;
};

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void sleep_until_ns(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void run(const ReplayArgs& a) {
  // A bounded factor: 1e-300 waited past the end of time (and overflowed the deadline), inf
  // is --max by another name.
  if (!(a.speed >= 1e-3 && a.speed <= 1e6)) {
    throw host::InputError(fmt::format(
        "option --speed: {} is outside [0.001, 1e6] (as fast as possible: --max)", a.speed));
  }
  // candump, Vector ASC or BLF, chosen by content.
  const canlog::ReadResult in = canlog::read_log(a.log);
  hal::socketcan::SocketCanConfig cfg;
  cfg.interface_name = a.iface.c_str();
  cfg.filter_count = 0;
  cfg.tx_retry_count = 50;  // a full queue at --max: wait for it rather than drop
  cfg.tx_retry_wait_us = 200;
  hal::socketcan::SocketCanPort port;
  const hal::CanStatus os = port.open(cfg);
  if (os != hal::CanStatus::kOk) {
    throw host::InputError("interface " + a.iface + ": " + port.last_error());
  }
  std::size_t sent = 0;
  std::size_t dropped = 0;
  bool lost = false;
  const std::int64_t start_ns = monotonic_ns();
  const std::int64_t t0_us = in.frames.empty() ? 0 : in.frames.front().timed.timestamp_us;
  for (const canlog::LogFrame& f : in.frames) {
    if (!a.max) {
      const double rel_ns = static_cast<double>(f.timed.timestamp_us - t0_us) * 1000.0 / a.speed;
      sleep_until_ns(start_ns + static_cast<std::int64_t>(rel_ns));
    }
    hal::CanStatus s = port.transmit(f.timed.frame);
    if (s == hal::CanStatus::kInterfaceLost) {
      // Keep the log's clock running: frames due while the interface is gone are not
      // sent (counted); the port re-opens the interface by name when it returns.
      if (!lost) std::fprintf(stderr, "replay: %s: interface lost\n", a.iface.c_str());
      lost = true;
      ++dropped;
      continue;
    }
    if (lost && s == hal::CanStatus::kOk) {
      std::fprintf(stderr, "replay: %s: interface back\n", a.iface.c_str());
      lost = false;
    }
    if (s == hal::CanStatus::kOk) {
      ++sent;
    } else {
      ++dropped;
    }
  }
  const double secs = static_cast<double>(monotonic_ns() - start_ns) * 1e-9;
  std::printf("replay: %zu frames sent, %zu not sent, %.3f s, %.0f frames/s -> %s\n", sent, dropped,
              secs, secs > 0 ? static_cast<double>(sent) / secs : 0.0, a.iface.c_str());
  if (dropped != 0) throw host::InputError(std::to_string(dropped) + " frames could not be sent");
}
}  // namespace

void register_replay_command(CLI::App& app) {
  auto args = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "Send a candump log to a CAN interface");
  cmd->add_option("log", args->log, "CAN log: candump, Vector ASC or BLF")
      ->required()
      ->check(CLI::ExistingFile);  // as `sideslip log`: a missing log is a bad argument, exit 2
  cmd->add_option("--iface", args->iface, "CAN interface, e.g. vcan0")->required();
  CLI::Option* speed = cmd->add_option("--speed", args->speed, "replay N times faster (default 1)");
  cmd->add_flag("--max", args->max, "as fast as possible")->excludes(speed);
  cmd->callback([args]() { run(*args); });
}

}  // namespace sideslip::cli
