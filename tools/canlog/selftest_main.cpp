// sideslip-canlog-selftest: writes a deterministic candump log plus a JSON dump of the same
// frames, so that independent readers (python-can, can-utils log2long/log2asc) can be checked
// against what sideslip meant to write. Also re-reads the log with our own reader.
//
// Usage:
//   sideslip-canlog-selftest write LOG JSON [--ns] [--full]
//     --ns    9 fractional digits instead of 6
//     --full  include features that python-can 4.1 / can-utils 2020.11 do not read
//             (len8_dlc "_X", FD flags A-F, error frames without the bus-error class bit)
//   sideslip-canlog-selftest dump LOG JSON    (reads LOG, writes its frames as JSON)
// Exit status: 0 on success, 1 on a failed self-check, 2 on usage or I/O errors.
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "canlog/candump.hpp"

namespace {

using sideslip::canlog::Direction;
using sideslip::canlog::LogFrame;

// xorshift64: fixed sequence on every platform, so the log is byte-identical everywhere.
class Rng {
 public:
  std::uint32_t next(std::uint32_t bound) {
    state_ ^= state_ << 13U;
    state_ ^= state_ >> 7U;
    state_ ^= state_ << 17U;
    return static_cast<std::uint32_t>(state_ % bound);
  }

 private:
  std::uint64_t state_{0x9E3779B97F4A7C15ULL};
};

LogFrame base(std::int64_t t_us, const char* ifname) {
  LogFrame f;
  f.timed.timestamp_us = t_us;
  f.interface_name = ifname;
  return f;
}

void fill(LogFrame* f, std::uint8_t len, Rng* rng) {
  f->timed.frame.len = len;
  for (std::uint8_t i = 0; i < len; ++i) {
    f->timed.frame.data[i] = static_cast<std::uint8_t>(rng->next(256));
  }
}

std::vector<LogFrame> make_frames(bool full) {
  Rng rng;
  std::vector<LogFrame> out;
  std::int64_t t = 1'436'509'052'249'713;
  const char* const ifnames[] = {"can0", "can1", "vcan10"};
  // Hand-picked edge cases first.
  {
    LogFrame f = base(0, "can0");  // epoch: seconds padded to 10 digits
    fill(&f, 0, &rng);
    out.push_back(f);
  }
  {
    LogFrame f = base(t, "can0");
    f.timed.frame.id = 0x7FF;
    fill(&f, 8, &rng);
    out.push_back(f);
  }
  {
    LogFrame f = base(t, "can0");  // extended ID 0 still has 8 digits
    f.timed.frame.extended = true;
    fill(&f, 1, &rng);
    out.push_back(f);
  }
  {
    LogFrame f = base(t + 1, "can1");
    f.timed.frame.extended = true;
    f.timed.frame.id = 0x1FFFFFFF;
    fill(&f, 8, &rng);
    f.direction = Direction::tx;
    out.push_back(f);
  }
  {
    LogFrame f = base(t + 2, "can0");  // error frame, bus-error class (python-can needs it)
    f.timed.frame.error = true;
    f.timed.frame.id = 0x00000080;
    fill(&f, 8, &rng);
    out.push_back(f);
  }
  for (const std::uint8_t len : std::initializer_list<std::uint8_t>{0, 5, 8}) {
    LogFrame f = base(t + 3, "can0");
    f.timed.frame.id = 0x123;
    f.timed.frame.remote = true;
    f.timed.frame.len = len;
    out.push_back(f);
  }
  for (const std::uint8_t len :
       std::initializer_list<std::uint8_t>{0, 1, 8, 12, 16, 20, 24, 32, 48, 64}) {
    LogFrame f = base(t + 4, "vcan10");
    f.timed.frame.id = 0x3A5;
    f.timed.frame.fd = true;
    f.timed.frame.fd_flags = static_cast<std::uint8_t>(len % 4U);
    fill(&f, len, &rng);
    f.direction = Direction::rx;
    out.push_back(f);
  }
  if (full) {
    LogFrame dlc = base(t + 5, "can0");
    dlc.timed.frame.id = 0x100;
    fill(&dlc, 8, &rng);
    dlc.len8_dlc = 0xF;
    out.push_back(dlc);
    LogFrame rdlc = base(t + 5, "can0");
    rdlc.timed.frame.id = 0x101;
    rdlc.timed.frame.remote = true;
    rdlc.timed.frame.len = 8;
    rdlc.len8_dlc = 9;
    out.push_back(rdlc);
    LogFrame flags = base(t + 5, "can0");
    flags.timed.frame.id = 0x102;
    flags.timed.frame.fd = true;
    flags.timed.frame.fd_flags = 0xF;
    fill(&flags, 2, &rng);
    out.push_back(flags);
    LogFrame err = base(t + 5, "can0");
    err.timed.frame.error = true;
    err.timed.frame.id = 0x04;  // controller problem, no bus-error bit
    fill(&err, 8, &rng);
    out.push_back(err);
  }
  // Then a pseudo-random stream resembling bus traffic.
  static constexpr std::uint8_t kFdLens[] = {0, 3, 8, 12, 16, 20, 24, 32, 48, 64};
  for (int i = 0; i < 300; ++i) {
    t += 1 + static_cast<std::int64_t>(rng.next(20'000));
    LogFrame f = base(t, ifnames[rng.next(3)]);
    switch (rng.next(10)) {
      case 0:  // extended data
        f.timed.frame.extended = true;
        f.timed.frame.id = rng.next(0x20000000U);
        fill(&f, static_cast<std::uint8_t>(rng.next(9)), &rng);
        break;
      case 1:  // remote
        f.timed.frame.id = rng.next(0x800U);
        f.timed.frame.extended = rng.next(2) == 1U;
        if (f.timed.frame.extended) f.timed.frame.id = rng.next(0x20000000U);
        f.timed.frame.remote = true;
        f.timed.frame.len = static_cast<std::uint8_t>(rng.next(9));
        break;
      case 2:  // FD
        f.timed.frame.id = rng.next(0x800U);
        f.timed.frame.fd = true;
        f.timed.frame.fd_flags = static_cast<std::uint8_t>(rng.next(full ? 16U : 4U));
        fill(&f, kFdLens[rng.next(10)], &rng);
        break;
      default:  // standard data, the common case
        f.timed.frame.id = rng.next(0x800U);
        fill(&f, static_cast<std::uint8_t>(rng.next(9)), &rng);
        break;
    }
    const std::uint32_t dir = rng.next(4);
    f.direction = dir == 0U ? Direction::rx : dir == 1U ? Direction::tx : Direction::none;
    out.push_back(f);
  }
  return out;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

void write_json(const std::string& path, const std::vector<LogFrame>& frames) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << "[\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const LogFrame& lf = frames[i];
    const auto& f = lf.timed.frame;
    std::string data;
    char hex[3];
    for (std::size_t b = 0; b < (f.remote ? 0U : f.len); ++b) {
      std::snprintf(hex, sizeof hex, "%02X", f.data[b]);
      data += hex;
    }
    const char* dir = lf.direction == Direction::rx   ? "R"
                      : lf.direction == Direction::tx ? "T"
                                                      : "";
    out << "  {\"t_us\": " << lf.timed.timestamp_us
        << ", \"ifname\": " << json_string(lf.interface_name) << ", \"id\": " << f.id
        << ", \"extended\": " << (f.extended ? "true" : "false")
        << ", \"remote\": " << (f.remote ? "true" : "false")
        << ", \"fd\": " << (f.fd ? "true" : "false")
        << ", \"error\": " << (f.error ? "true" : "false")
        << ", \"fd_flags\": " << static_cast<int>(f.fd_flags)
        << ", \"len\": " << static_cast<int>(f.len)
        << ", \"len8_dlc\": " << static_cast<int>(lf.len8_dlc) << ", \"data\": \"" << data
        << "\", \"dir\": \"" << dir << "\"}" << (i + 1 < frames.size() ? ",\n" : "\n");
  }
  out << "]\n";
  if (!out) throw std::runtime_error(path + ": write error");
}

int usage() {
  std::cerr << "usage: sideslip-canlog-selftest write LOG JSON [--ns] [--full]\n"
               "       sideslip-canlog-selftest dump LOG JSON\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() < 3) return usage();
    if (args[0] == "dump") {
      if (args.size() != 3) return usage();
      write_json(args[2], sideslip::canlog::read_candump_file(args[1]).frames);
      return 0;
    }
    if (args[0] != "write") return usage();
    sideslip::canlog::WriteOptions options;
    bool full = false;
    for (std::size_t i = 3; i < args.size(); ++i) {
      if (args[i] == "--ns") {
        options.fraction_digits = 9;
      } else if (args[i] == "--full") {
        full = true;
      } else {
        return usage();
      }
    }
    const std::vector<LogFrame> frames = make_frames(full);
    sideslip::canlog::write_candump_file(args[1], frames, options);
    write_json(args[2], frames);
    // Our own reader must give the frames back exactly (round-trip property).
    const auto back = sideslip::canlog::read_candump_file(args[1]).frames;
    if (back != frames) {
      std::cerr << "sideslip-canlog-selftest: re-reading " << args[1]
                << " did not give the written frames back\n";
      return 1;
    }
    std::cout << "wrote " << frames.size() << " frames to " << args[1] << " and " << args[2]
              << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sideslip-canlog-selftest: " << e.what() << "\n";
    return 2;
  }
}
