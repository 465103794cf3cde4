// candump log reader and writer; the grammar is documented in candump.hpp.
#include "canlog/candump.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <utility>

namespace sideslip::canlog {
namespace {

constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // Linux CAN_ERR_FLAG
constexpr std::int64_t kUsPerSecond = 1'000'000;
constexpr std::uint8_t kMinRawDlc = 9;
constexpr std::uint8_t kMaxRawDlc = 15;

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_ws(char c) {
  return c == ' ' || c == '\t';
}
bool is_visible(char c) {
  return c >= 0x21 && c <= 0x7E;
}
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool valid_fd_length(std::size_t len) {
  constexpr std::array<std::size_t, 7> kLong = {12, 16, 20, 24, 32, 48, 64};
  return len <= 8 || std::find(kLong.begin(), kLong.end(), len) != kLong.end();
}

// Printable excerpt of what the parser met, for error messages.
std::string excerpt(std::string_view rest) {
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

void check_writable(bool ok, const LogFrame& f, const char* why) {
  if (ok) return;
  std::ostringstream msg;
  msg << "candump writer: frame id 0x" << std::hex << std::uppercase << f.timed.frame.id << " on '"
      << f.interface_name << "' at " << std::dec << f.timed.timestamp_us
      << " us cannot be written: " << why;
  throw std::invalid_argument(msg.str());
}

void append_hex(std::string* out, std::uint32_t value, int digits) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (int shift = (digits - 1) * 4; shift >= 0; shift -= 4) {
    out->push_back(kHex[(value >> static_cast<unsigned>(shift)) & 0x0FU]);
  }
}

void append_decimal(std::string* out, std::int64_t value, int min_digits) {
  std::array<char, 24> buf{};
  std::size_t n = 0;
  do {
    buf[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value > 0);
  for (auto pad = static_cast<std::size_t>(min_digits); n < pad; --pad) out->push_back('0');
  while (n > 0) out->push_back(buf[--n]);
}

}  // namespace

bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote ||
      a.fd != b.fd || a.error != b.error || a.fd_flags != b.fd_flags) {
    return false;
  }
  if (a.remote) return true;
  const std::size_t n = std::min<std::size_t>(a.len, hal::kCanFdMaxPayload);
  return std::memcmp(a.data, b.data, n) == 0;
}

bool operator==(const LogFrame& a, const LogFrame& b) {
  return a.timed.timestamp_us == b.timed.timestamp_us && a.interface_name == b.interface_name &&
         a.len8_dlc == b.len8_dlc && a.direction == b.direction &&
         same_frame(a.timed.frame, b.timed.frame);
}

CandumpParseError::CandumpParseError(std::string file, std::size_t line, std::size_t column,
                                     std::string expected, std::string found)
    : std::runtime_error(file + ":" + std::to_string(line) + ":" + std::to_string(column) +
                         ": expected " + expected + ", found " + found),
      file_(std::move(file)),
      line_(line),
      column_(column),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

bool parse_candump_line(std::string_view line, LogFrame* out, std::string_view file,
                        std::size_t line_number) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (std::all_of(line.begin(), line.end(), is_ws)) return false;
  if (line.front() == '#') return false;
  *out = LogFrame{};
  LineParser parser(line, file, line_number);
  parser.parse_record(out);
  return true;
}

CandumpReader::CandumpReader(std::istream& in, std::string file_name, ReadOptions options)
    : in_(in), file_name_(std::move(file_name)), options_(options) {}

bool CandumpReader::next(LogFrame* out) {
  while (std::getline(in_, buffer_)) {
    ++line_number_;
    try {
      if (parse_candump_line(buffer_, out, file_name_, line_number_)) return true;
    } catch (const CandumpParseError& e) {
      if (!options_.skip_malformed) throw;
      ++skipped_count_;
      if (skipped_.size() < options_.max_kept_diagnostics) {
        skipped_.push_back(SkippedLine{e.line(), e.column(), e.what()});
      }
    }
  }
  if (in_.bad()) throw std::runtime_error(file_name_ + ": read error");
  return false;
}

ReadResult read_candump(std::istream& in, const std::string& file_name,
                        const ReadOptions& options) {
  CandumpReader reader(in, file_name, options);
  ReadResult result;
  LogFrame frame;
  while (reader.next(&frame)) result.frames.push_back(std::move(frame));
  result.skipped_count = reader.skipped_count();
  result.skipped = reader.skipped();
  return result;
}

ReadResult read_candump_file(const std::string& path, const ReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open candump log for reading");
  return read_candump(in, path, options);
}

std::string format_candump_line(const LogFrame& frame, const WriteOptions& options) {
  const hal::CanFrame& f = frame.timed.frame;
  check_writable(options.fraction_digits == 6 || options.fraction_digits == 9, frame,
                 "fraction_digits must be 6 or 9");
  check_writable(frame.timed.timestamp_us >= 0, frame, "negative timestamp");
  check_writable(
      !frame.interface_name.empty() &&
          std::all_of(frame.interface_name.begin(), frame.interface_name.end(), is_visible),
      frame, "interface name empty or not printable ASCII without spaces");
  check_writable(frame.direction == Direction::none || frame.direction == Direction::rx ||
                     frame.direction == Direction::tx,
                 frame, "unknown direction");
  if (f.error) {
    check_writable(!f.extended && !f.remote && !f.fd && f.fd_flags == 0U, frame,
                   "an error frame is classic, not extended/remote/FD");
    check_writable(f.id <= hal::kCanExtendedIdMask, frame, "error class exceeds 29 bits");
  } else if (f.extended) {
    check_writable(f.id <= hal::kCanExtendedIdMask, frame, "extended ID exceeds 29 bits");
  } else {
    check_writable(f.id <= hal::kCanStandardIdMask, frame, "standard ID exceeds 11 bits");
  }
  if (f.fd) {
    check_writable(!f.remote, frame, "CAN FD has no remote frames");
    check_writable(valid_fd_length(f.len), frame, "length is not a CAN FD length");
    check_writable(f.fd_flags <= 0x0FU, frame, "FD flags exceed one hex digit");
    check_writable(frame.len8_dlc == 0U, frame, "len8_dlc is for classic frames");
  } else {
    check_writable(f.len <= hal::kCanMaxPayload, frame, "classic frame longer than 8 bytes");
    check_writable(f.fd_flags == 0U, frame, "FD flags on a classic frame");
    check_writable(
        frame.len8_dlc == 0U || (frame.len8_dlc >= kMinRawDlc && frame.len8_dlc <= kMaxRawDlc &&
                                 f.len == hal::kCanMaxPayload),
        frame, "len8_dlc must be 9..15 on an 8-byte classic frame");
  }

  std::string out;
  out.reserve(48 + 2U * f.len);
  const std::int64_t ts = frame.timed.timestamp_us;
  out.push_back('(');
  append_decimal(&out, ts / kUsPerSecond, 10);
  out.push_back('.');
  append_decimal(&out, ts % kUsPerSecond, 6);
  if (options.fraction_digits == 9) out += "000";
  out += ") ";
  out += frame.interface_name;
  out.push_back(' ');
  if (f.error) {
    append_hex(&out, f.id | kCanErrFlag, 8);
  } else {
    append_hex(&out, f.id, f.extended ? 8 : 3);
  }
  out.push_back('#');
  if (f.fd) {
    out.push_back('#');
    append_hex(&out, f.fd_flags, 1);
  }
  if (f.remote) {
    out.push_back('R');
    if (f.len > 0U) append_hex(&out, f.len, 1);
  } else {
    for (std::size_t i = 0; i < f.len; ++i) append_hex(&out, f.data[i], 2);
  }
  if (frame.len8_dlc != 0U) {
    out.push_back('_');
    append_hex(&out, frame.len8_dlc, 1);
  }
  if (frame.direction == Direction::rx) out += " R";
  if (frame.direction == Direction::tx) out += " T";
  return out;
}

CandumpWriter::CandumpWriter(std::ostream& out, WriteOptions options)
    : out_(out), options_(options) {}

void CandumpWriter::write(const LogFrame& frame) {
  const std::string line = format_candump_line(frame, options_);
  out_ << line << '\n';
  ++written_;
}

void write_candump(std::ostream& out, const std::vector<LogFrame>& frames,
                   const WriteOptions& options) {
  CandumpWriter writer(out, options);
  for (const LogFrame& frame : frames) writer.write(frame);
}

void write_candump_file(const std::string& path, const std::vector<LogFrame>& frames,
                        const WriteOptions& options) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open candump log for writing");
  write_candump(out, frames, options);
  out.flush();
  if (!out) throw std::runtime_error(path + ": write error");
}

}  // namespace sideslip::canlog
