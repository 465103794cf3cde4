// The candump line parser as it was before the zero-copy CandumpScanner (commit 4f48c29,
// tools/canlog/candump.cpp, std::getline + a cursor over each line), kept verbatim as an
// independent second implementation: tests/canlog and the candump fuzzer check that the
// production parser accepts the same lines, gives the same frames, and fails on the same
// lines with the same message (file:line:column, expected, found). Test-only code.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <istream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "canlog/candump.hpp"

namespace sideslip::canlog::reference {
namespace detail {

constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // Linux CAN_ERR_FLAG
constexpr std::int64_t kUsPerSecond = 1'000'000;
constexpr std::uint8_t kMinRawDlc = 9;
constexpr std::uint8_t kMaxRawDlc = 15;

inline bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
inline bool is_ws(char c) {
  return c == ' ' || c == '\t';
}
inline bool is_visible(char c) {
  return c >= 0x21 && c <= 0x7E;
}
inline int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

inline bool valid_fd_length(std::size_t len) {
  constexpr std::array<std::size_t, 7> kLong = {12, 16, 20, 24, 32, 48, 64};
  return len <= 8 || std::find(kLong.begin(), kLong.end(), len) != kLong.end();
}

// Printable excerpt of what the parser met, for error messages.
inline std::string excerpt(std::string_view rest) {
  if (rest.empty()) return "end of line";
  constexpr std::size_t kMax = 20;
  std::string out = "'";
  for (std::size_t i = 0; i < rest.size() && i < kMax; ++i) {
    const char c = rest[i];
    if (c >= 0x20 && c <= 0x7E) {
      out += c;
    } else {
      static constexpr char kHex[] = "0123456789ABCDEF";
      const auto u = static_cast<unsigned char>(c);
      out += "\\x";
      out += kHex[u >> 4U];
      out += kHex[u & 0x0FU];
    }
  }
  if (rest.size() > kMax) out += "...";
  out += "'";
  return out;
}

// Cursor over one line; every error carries the 1-based column of the offending byte.
class LineParser {
 public:
  LineParser(std::string_view line, std::string_view file, std::size_t line_number)
      : line_(line), file_(file), line_number_(line_number) {}

  [[noreturn]] void fail_at(std::size_t pos, const std::string& expected) const {
    throw CandumpParseError(std::string(file_), line_number_, pos + 1, expected,
                            excerpt(line_.substr(std::min(pos, line_.size()))));
  }
  [[noreturn]] void fail(const std::string& expected) const { fail_at(pos_, expected); }

  bool at_end() const { return pos_ >= line_.size(); }
  char peek() const { return at_end() ? '\0' : line_[pos_]; }
  std::size_t pos() const { return pos_; }

  void expect(char c, const char* what) {
    if (peek() != c || at_end()) fail(what);
    ++pos_;
  }
  void expect_ws(const char* what) {
    if (!is_ws(peek())) fail(what);
    while (is_ws(peek())) ++pos_;
  }

  void parse_record(LogFrame* out) {
    expect('(', "'(' starting a timestamp, or '#' starting a comment");
    out->timed.timestamp_us = parse_timestamp();
    expect_ws("whitespace after the timestamp");
    const std::size_t if_start = pos_;
    while (is_visible(peek())) ++pos_;
    if (pos_ == if_start) fail("an interface name");
    out->interface_name.assign(line_.substr(if_start, pos_ - if_start));
    expect_ws("whitespace after the interface name");
    parse_frame(out);
    parse_tail(out);
  }

 private:
  std::int64_t parse_timestamp() {
    constexpr std::int64_t kMaxSeconds =
        (std::numeric_limits<std::int64_t>::max() - (kUsPerSecond - 1)) / kUsPerSecond;
    const std::size_t start = pos_;
    std::int64_t seconds = 0;
    while (is_digit(peek())) {
      seconds = seconds * 10 + (peek() - '0');
      if (seconds > kMaxSeconds) fail_at(start, "timestamp seconds within 64-bit microseconds");
      ++pos_;
    }
    if (pos_ == start) fail("decimal seconds of the timestamp");
    expect('.', "'.' between timestamp seconds and fraction");
    const std::size_t frac_start = pos_;
    std::int64_t fraction = 0;
    while (is_digit(peek()) && pos_ - frac_start < 9) {
      fraction = fraction * 10 + (peek() - '0');
      ++pos_;
    }
    const std::size_t digits = pos_ - frac_start;
    if ((digits != 6 && digits != 9) || is_digit(peek())) {
      fail_at(frac_start, "6 or 9 fractional digits of the timestamp");
    }
    if (digits == 9) fraction /= 1000;  // nanoseconds: sub-microsecond digits are truncated
    expect(')', "')' closing the timestamp");
    return seconds * kUsPerSecond + fraction;
  }

  // Counts hex digits from pos_ without consuming them.
  std::size_t hex_run() const {
    std::size_t n = 0;
    while (pos_ + n < line_.size() && hex_value(line_[pos_ + n]) >= 0) ++n;
    return n;
  }

  void parse_frame(LogFrame* out) {
    hal::CanFrame& f = out->timed.frame;
    const std::size_t id_start = pos_;
    const std::size_t digits = hex_run();
    if (digits != 3 && digits != 8) {
      fail("a CAN ID of 3 (standard) or 8 (extended) hex digits followed by '#'");
    }
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < digits; ++i) {
      value = (value << 4U) | static_cast<std::uint32_t>(hex_value(line_[pos_ + i]));
    }
    pos_ += digits;
    if (digits == 3) {
      if (value > hal::kCanStandardIdMask) fail_at(id_start, "a standard CAN ID <= 7FF");
      f.id = value;
    } else if ((value & ~(kCanErrFlag | hal::kCanExtendedIdMask)) != 0U) {
      fail_at(id_start, "an 8-digit CAN ID with bits 30 and 31 clear");
    } else if ((value & kCanErrFlag) != 0U) {
      f.error = true;
      f.id = value & hal::kCanExtendedIdMask;
    } else {
      f.extended = true;
      f.id = value;
    }
    expect('#', "'#' after the CAN ID");

    if (peek() == '#') {
      ++pos_;
      if (f.error) fail_at(pos_ - 1, "classic data after '#' (error frames are not CAN FD)");
      f.fd = true;
      const int flags = hex_value(peek());
      if (flags < 0) fail("one hex digit of CAN FD flags after '##'");
      f.fd_flags = static_cast<std::uint8_t>(flags);
      ++pos_;
      const std::size_t data_start = pos_;
      parse_data(&f, hal::kCanFdMaxPayload);
      if (!valid_fd_length(f.len)) {
        fail_at(data_start, "a CAN FD length (0-8, 12, 16, 20, 24, 32, 48 or 64 bytes), not " +
                                std::to_string(f.len));
      }
      return;
    }
    if (peek() == 'R' || peek() == 'r') {
      if (f.error) fail("data bytes (error frames are not remote frames)");
      ++pos_;
      f.remote = true;
      if (is_digit(peek())) {
        if (peek() > '8') fail("a remote frame length digit 0-8");
        f.len = static_cast<std::uint8_t>(peek() - '0');
        ++pos_;
        if (f.len == hal::kCanMaxPayload) parse_raw_dlc(out);
      } else if (hex_value(peek()) >= 0) {
        fail("a remote frame length digit 0-8");
      }
      return;
    }
    parse_data(&f, hal::kCanMaxPayload);
    if (f.len == hal::kCanMaxPayload) {
      parse_raw_dlc(out);
    } else if (peek() == '_') {
      fail("'_' raw DLC only after exactly 8 data bytes");
    }
  }

  void parse_raw_dlc(LogFrame* out) {
    if (peek() != '_') return;
    ++pos_;
    const int dlc = hex_value(peek());
    if (dlc < kMinRawDlc || dlc > kMaxRawDlc) fail("a raw DLC digit 9-F after '_'");
    out->len8_dlc = static_cast<std::uint8_t>(dlc);
    ++pos_;
  }

  void parse_data(hal::CanFrame* f, std::size_t max_len) {
    std::size_t len = 0;
    for (;;) {
      const bool dot = peek() == '.';
      if (dot) ++pos_;
      const int hi = hex_value(peek());
      if (hi < 0) {
        if (dot) fail("two hex digits of a data byte after '.'");
        break;
      }
      if (len == max_len) {
        fail(max_len == hal::kCanMaxPayload ? "end of data: at most 8 bytes in a classic frame"
                                            : "end of data: at most 64 bytes in a CAN FD frame");
      }
      ++pos_;
      const int lo = hex_value(peek());
      if (lo < 0) fail("the second hex digit of data byte " + std::to_string(len));
      ++pos_;
      f->data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    }
    f->len = static_cast<std::uint8_t>(len);
  }

  void parse_tail(LogFrame* out) {
    if (at_end()) return;
    if (!is_ws(peek())) fail("end of line or whitespace after the frame");
    while (is_ws(peek())) ++pos_;
    if (at_end()) return;
    const char marker = peek();
    if (marker == 'R' || marker == 'T') {
      ++pos_;
      while (is_ws(peek())) ++pos_;
      if (at_end()) {
        out->direction = marker == 'R' ? Direction::rx : Direction::tx;
        return;
      }
      fail("end of line after the direction marker");
    }
    fail("end of line or a direction marker 'R' or 'T'");
  }

  std::string_view line_;
  std::string_view file_;
  std::size_t line_number_;
  std::size_t pos_{0};
};

}  // namespace detail

inline bool parse_candump_line(std::string_view line, LogFrame* out,
                               std::string_view file = "<input>", std::size_t line_number = 1) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (std::all_of(line.begin(), line.end(), detail::is_ws)) return false;
  if (line.front() == '#') return false;
  *out = LogFrame{};
  detail::LineParser parser(line, file, line_number);
  parser.parse_record(out);
  return true;
}

// Every line of text as the old CandumpReader split it (std::getline): frames in order, or
// the first error's message (the reference for read_candump in strict mode).
struct ReferenceRead {
  std::vector<LogFrame> frames;
  bool failed{false};
  std::string error;  // CandumpParseError::what() of the first bad line
};

inline ReferenceRead read_all(std::istream& in, const std::string& file_name) {
  ReferenceRead r;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    LogFrame f;
    try {
      if (reference::parse_candump_line(line, &f, file_name, n)) r.frames.push_back(f);
    } catch (const CandumpParseError& e) {
      r.failed = true;
      r.error = e.what();
      return r;
    }
  }
  return r;
}

}  // namespace sideslip::canlog::reference
