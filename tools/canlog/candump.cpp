// candump log reader and writer; the grammar is documented in candump.hpp.
#include "canlog/candump.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <utility>

namespace sideslip::canlog {
namespace {

constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // Linux CAN_ERR_FLAG
constexpr std::int64_t kUsPerSecond = 1'000'000;
constexpr std::uint8_t kMinRawDlc = 9;
constexpr std::uint8_t kMaxRawDlc = 15;
// Bytes that must be readable after the LF of any line the parser sees: it loads whole 8-byte
// words from anywhere in the line (at most 20 bytes past a byte of the line), and LineParser's
// callers guarantee these.
constexpr std::size_t kPadding = 32;
constexpr bool kBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_ws(char c) {
  return c == ' ' || c == '\t';
}
bool is_visible(char c) {
  return c >= 0x21 && c <= 0x7E;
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

// Byte classes by table lookup: one load per byte instead of range tests (the hot path of
// every loop below). hex[c] is the digit value or -1.
struct ByteTables {
  std::array<std::int8_t, 256> hex{};
  std::array<bool, 256> visible{};
};
constexpr ByteTables make_tables() {
  ByteTables t{};
  for (int c = 0; c < 256; ++c) {
    t.hex[static_cast<std::size_t>(c)] = -1;
    t.visible[static_cast<std::size_t>(c)] = c >= 0x21 && c <= 0x7E;
  }
  for (int c = '0'; c <= '9'; ++c)
    t.hex[static_cast<std::size_t>(c)] = static_cast<std::int8_t>(c - '0');
  for (int c = 'A'; c <= 'F'; ++c) {
    t.hex[static_cast<std::size_t>(c)] = static_cast<std::int8_t>(c - 'A' + 10);
    t.hex[static_cast<std::size_t>(c + 'a' - 'A')] = static_cast<std::int8_t>(c - 'A' + 10);
  }
  return t;
}
constexpr ByteTables kTables = make_tables();

int hex_of(char c) {
  return kTables.hex[static_cast<unsigned char>(c)];
}
bool visible_of(char c) {
  return kTables.visible[static_cast<unsigned char>(c)];
}

// Cursor over one line held in a buffer where the line's terminator (LF, after an optional
// CR) is readable. Every byte class the grammar tests (digit, hex, whitespace, visible, and
// each literal) fails on CR and LF, so the scanning loops stop at the terminator without a
// bounds check; only "is this the end of the line" looks at it explicitly. Every error
// carries the 1-based column of the offending byte.
// The per-line hot path is forced inline into one function (calls with their register saves
// were a sixth of the time); the error paths stay out of line (fail_at is cold).
class LineParser {
 public:
  LineParser(const char* line, std::string_view file, std::size_t line_number)
      : begin_(line), p_(line), file_(file), line_number_(line_number) {}

  // End of line: LF, or the CR of a final CR LF (a CR elsewhere is an ordinary byte).
  static bool is_end(const char* p) { return *p == '\n' || (*p == '\r' && p[1] == '\n'); }

  // The byte after the line's LF.
  static const char* after_line(const char* p) {
    while (*p != '\n') ++p;
    return p + 1;
  }

  [[noreturn]] [[gnu::cold]] [[gnu::noinline]] void fail_at(const char* pos,
                                                            const std::string& expected) const {
    const char* end = begin_;
    while (*end != '\n') ++end;
    if (end > begin_ && end[-1] == '\r') --end;  // the CR of CR LF is not part of the line
    const char* from = std::min(pos, end);
    throw CandumpParseError(std::string(file_), line_number_,
                            static_cast<std::size_t>(pos - begin_) + 1, expected,
                            excerpt(std::string_view(from, static_cast<std::size_t>(end - from))));
  }
  [[noreturn]] void fail(const std::string& expected) const { fail_at(p_, expected); }

  // Returns true for a record (filled into *out), false for a blank or comment line; either
  // way *next is the first byte of the following line.
  [[gnu::always_inline]] bool parse_line(LogFrameView* out, const char** next) {
    if (*p_ != '(') {
      if (*p_ == '#') {
        *next = after_line(p_);
        return false;
      }
      const char* q = p_;
      while (is_ws(*q)) ++q;
      if (is_end(q)) {
        *next = after_line(q);
        return false;
      }
    }
    clear(out);
    parse_record(out);
    *next = after_line(p_);
    return true;
  }

 private:
  // *out = LogFrameView{}, field by field: GCC -O2 turns the aggregate assignment into a
  // `rep stos`, whose start-up cost was a tenth of the whole line.
  static void clear(LogFrameView* out) {
    hal::CanFrame& f = out->timed.frame;
    out->timed.timestamp_us = 0;
    f.id = 0;
    f.len = 0;
    f.extended = false;
    f.remote = false;
    f.fd = false;
    f.error = false;
    f.fd_flags = 0;
    static constexpr std::array<std::uint8_t, sizeof f.data> kZero{};
    std::memcpy(f.data, kZero.data(), sizeof f.data);
    out->interface_name = {};
    out->len8_dlc = 0;
    out->direction = Direction::none;
  }

  [[gnu::always_inline]] void expect(char c, const char* what) {
    if (*p_ != c) fail(what);
    ++p_;
  }
  [[gnu::always_inline]] void expect_ws(const char* what) {
    if (!is_ws(*p_)) fail(what);
    do {
      ++p_;
    } while (is_ws(*p_));
  }

  [[gnu::always_inline]] void parse_record(LogFrameView* out) {
    expect('(', "'(' starting a timestamp, or '#' starting a comment");
    out->timed.timestamp_us = parse_timestamp();
    expect_ws("whitespace after the timestamp");
    const char* if_start = p_;
    while (visible_of(*p_)) ++p_;
    if (p_ == if_start) fail("an interface name");
    out->interface_name = std::string_view(if_start, static_cast<std::size_t>(p_ - if_start));
    expect_ws("whitespace after the interface name");
    parse_frame(out);
    parse_tail(out);
  }

  // 8 bytes as a little-endian word (memcpy: no alignment or aliasing assumption).
  static std::uint64_t load8(const char* p) {
    std::uint64_t v = 0;
    std::memcpy(&v, p, sizeof v);
    if constexpr (kBigEndian) v = __builtin_bswap64(v);
    return v;
  }
  // True when all 8 bytes of v are ASCII digits.
  static bool all_digits(std::uint64_t v) {
    return (v & 0xF0F0F0F0F0F0F0F0ULL) == 0x3030303030303030ULL &&
           ((v + 0x0606060606060606ULL) & 0xF0F0F0F0F0F0F0F0ULL) == 0x3030303030303030ULL;
  }
  // The 8 digits of v (first byte most significant) as an integer, in three multiplies
  // (pairs, then quads, then the whole word) instead of a serial chain of eight.
  static std::uint64_t digits8(std::uint64_t v) {
    v -= 0x3030303030303030ULL;
    v = (v * 10U) + (v >> 8U);
    v = (((v & 0x000000FF000000FFULL) * (100U + (1000000ULL << 32U))) +
         (((v >> 16U) & 0x000000FF000000FFULL) * (1U + (10000ULL << 32U)))) >>
        32U;
    return v;
  }

  // The layout candump writes, "DDDDDDDDDD.DDDDDD)" (10 + 6 digits), checked and converted a
  // word at a time; anything else (other widths, 9 fractional digits, errors) takes the
  // byte loop below, which gives the same value for this layout. Reads p_[0, 19): within the
  // padding.
  [[gnu::always_inline]] bool parse_timestamp_fast(std::int64_t* us) {
    const char* p = p_;
    const std::uint64_t head = load8(p);
    // ".DDDDDD)" shifted so that its 6 digits follow two '0's: "00DDDDDD".
    const std::uint64_t frac = (load8(p + 11) << 16U) | 0x3030U;
    if (!all_digits(head) || !is_digit(p[8]) || !is_digit(p[9]) || p[10] != '.' ||
        !all_digits(frac) || p[17] != ')') {
      return false;
    }
    const auto seconds = static_cast<std::int64_t>(digits8(head) * 100U +
                                                   static_cast<std::uint64_t>(p[8] - '0') * 10U +
                                                   static_cast<std::uint64_t>(p[9] - '0'));
    *us = seconds * kUsPerSecond + static_cast<std::int64_t>(digits8(frac));
    p_ += 18;
    return true;
  }

  // 8 hex digits of v (first byte first) into 4 bytes; false unless all 8 are hex digits.
  // Byte-wise range tests on the whole word (no byte is >= 0x80, so no carry crosses bytes).
  static bool hex8(std::uint64_t v, std::uint8_t* out) {
    constexpr std::uint64_t k01 = 0x0101010101010101ULL;
    constexpr std::uint64_t k80 = 0x8080808080808080ULL;
    if ((v & k80) != 0U) return false;
    const std::uint64_t digit = (v + (0x80U - '0') * k01) & ~(v + (0x7FU - '9') * k01) & k80;
    const std::uint64_t folded = v | 0x2020202020202020ULL;  // 'A'-'F' -> 'a'-'f', only those
    const std::uint64_t letter =
        (folded + (0x80U - 'a') * k01) & ~(folded + (0x7FU - 'f') * k01) & k80;
    if ((digit | letter) != k80) return false;
    const std::uint64_t nibbles = (v & 0x0F0F0F0F0F0F0F0FULL) + (letter >> 7U) * 9U;
    std::uint64_t t = (nibbles << 4U) | (nibbles >> 8U);  // even bytes: high << 4 | low
    t &= 0x00FF00FF00FF00FFULL;
    t = (t | (t >> 8U)) & 0x0000FFFF0000FFFFULL;
    t = (t | (t >> 16U)) & 0x00000000FFFFFFFFULL;
    auto bytes = static_cast<std::uint32_t>(t);  // first data byte in the low byte
    if constexpr (kBigEndian) bytes = __builtin_bswap32(bytes);
    std::memcpy(out, &bytes, sizeof bytes);
    return true;
  }

  // Exact integer arithmetic: seconds and microseconds, never a float.
  [[gnu::always_inline]] std::int64_t parse_timestamp() {
    std::int64_t fast_us = 0;
    if (parse_timestamp_fast(&fast_us)) return fast_us;
    return parse_timestamp_general();
  }

  [[gnu::noinline]] std::int64_t parse_timestamp_general() {
    constexpr std::int64_t kMaxSeconds =
        (std::numeric_limits<std::int64_t>::max() - (kUsPerSecond - 1)) / kUsPerSecond;
    const char* start = p_;
    std::int64_t seconds = 0;
    while (is_digit(*p_)) {
      seconds = seconds * 10 + (*p_ - '0');
      if (seconds > kMaxSeconds) fail_at(start, "timestamp seconds within 64-bit microseconds");
      ++p_;
    }
    if (p_ == start) fail("decimal seconds of the timestamp");
    expect('.', "'.' between timestamp seconds and fraction");
    const char* frac_start = p_;
    std::int64_t fraction = 0;
    while (is_digit(*p_) && p_ - frac_start < 9) {
      fraction = fraction * 10 + (*p_ - '0');
      ++p_;
    }
    const auto digits = p_ - frac_start;
    if ((digits != 6 && digits != 9) || is_digit(*p_)) {
      fail_at(frac_start, "6 or 9 fractional digits of the timestamp");
    }
    if (digits == 9) fraction /= 1000;  // nanoseconds: sub-microsecond digits are truncated
    expect(')', "')' closing the timestamp");
    return seconds * kUsPerSecond + fraction;
  }

  [[gnu::always_inline]] void parse_frame(LogFrameView* out) {
    hal::CanFrame& f = out->timed.frame;
    const char* id_start = p_;
    // A run of more than 8 hex digits is an error whatever follows, so count at most 9.
    // Fast path first: a standard ID, "HHH#" (reads within the padding).
    std::uint32_t value = 0;
    std::size_t digits = 0;
    const int h0 = hex_of(p_[0]);
    const int h1 = hex_of(p_[1]);
    const int h2 = hex_of(p_[2]);
    if ((h0 | h1 | h2) >= 0 && p_[3] == '#') {
      value = static_cast<std::uint32_t>((h0 << 8) | (h1 << 4) | h2);
      digits = 3;
    } else {
      for (int h = h0; h >= 0 && digits < 9; h = hex_of(p_[digits])) {
        value = (value << 4U) | static_cast<std::uint32_t>(h);
        ++digits;
      }
    }
    if (digits != 3 && digits != 8) {
      fail("a CAN ID of 3 (standard) or 8 (extended) hex digits followed by '#'");
    }
    p_ += digits;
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

    if (*p_ == '#') {
      ++p_;
      if (f.error) fail_at(p_ - 1, "classic data after '#' (error frames are not CAN FD)");
      f.fd = true;
      const int flags = hex_of(*p_);
      if (flags < 0) fail("one hex digit of CAN FD flags after '##'");
      f.fd_flags = static_cast<std::uint8_t>(flags);
      ++p_;
      const char* data_start = p_;
      parse_data(&f, hal::kCanFdMaxPayload);
      if (!valid_fd_length(f.len)) {
        fail_at(data_start, "a CAN FD length (0-8, 12, 16, 20, 24, 32, 48 or 64 bytes), not " +
                                std::to_string(f.len));
      }
      return;
    }
    if (*p_ == 'R' || *p_ == 'r') {
      if (f.error) fail("data bytes (error frames are not remote frames)");
      ++p_;
      f.remote = true;
      if (is_digit(*p_)) {
        if (*p_ > '8') fail("a remote frame length digit 0-8");
        f.len = static_cast<std::uint8_t>(*p_ - '0');
        ++p_;
        if (f.len == hal::kCanMaxPayload) parse_raw_dlc(out);
      } else if (hex_of(*p_) >= 0) {
        fail("a remote frame length digit 0-8");
      }
      return;
    }
    parse_data(&f, hal::kCanMaxPayload);
    if (f.len == hal::kCanMaxPayload) {
      parse_raw_dlc(out);
    } else if (*p_ == '_') {
      fail("'_' raw DLC only after exactly 8 data bytes");
    }
  }

  void parse_raw_dlc(LogFrameView* out) {
    if (*p_ != '_') return;
    ++p_;
    const int dlc = hex_of(*p_);
    if (dlc < kMinRawDlc || dlc > kMaxRawDlc) fail("a raw DLC digit 9-F after '_'");
    out->len8_dlc = static_cast<std::uint8_t>(dlc);
    ++p_;
  }

  [[gnu::always_inline]] void parse_data(hal::CanFrame* f, std::size_t max_len) {
    std::size_t len = 0;
    // Fast paths: 8 hex digits (4 bytes) a word at a time, then whole hex pairs without
    // separators. Whatever stops them (a '.', the end, a bad digit, too many bytes) is
    // handled by the general loop, which starts over at the same byte and so reports exactly
    // what it would have. The word loads stay within the padding after the line.
    while (len + 4 <= max_len && hex8(load8(p_), f->data + len)) {
      len += 4;
      p_ += 8;
    }
    while (len < max_len) {
      const int hi = hex_of(p_[0]);
      if (hi < 0) break;
      const int lo = hex_of(p_[1]);  // readable: p_[0] is a hex digit, not the terminator
      if (lo < 0) break;
      f->data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
      p_ += 2;
    }
    for (;;) {
      const bool dot = *p_ == '.';
      if (dot) ++p_;
      const int hi = hex_of(*p_);
      if (hi < 0) {
        if (dot) fail("two hex digits of a data byte after '.'");
        break;
      }
      if (len == max_len) {
        fail(max_len == hal::kCanMaxPayload ? "end of data: at most 8 bytes in a classic frame"
                                            : "end of data: at most 64 bytes in a CAN FD frame");
      }
      // p_[1] is readable: *p_ is a hex digit, so not the terminator.
      const int lo = hex_of(p_[1]);
      if (lo < 0) {
        ++p_;
        fail("the second hex digit of data byte " + std::to_string(len));
      }
      p_ += 2;
      f->data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    }
    f->len = static_cast<std::uint8_t>(len);
  }

  [[gnu::always_inline]] void parse_tail(LogFrameView* out) {
    if (is_end(p_)) return;
    if (!is_ws(*p_)) fail("end of line or whitespace after the frame");
    while (is_ws(*p_)) ++p_;
    if (is_end(p_)) return;
    const char marker = *p_;
    if (marker == 'R' || marker == 'T') {
      ++p_;
      while (is_ws(*p_)) ++p_;
      if (is_end(p_)) {
        out->direction = marker == 'R' ? Direction::rx : Direction::tx;
        return;
      }
      fail("end of line after the direction marker");
    }
    fail("end of line or a direction marker 'R' or 'T'");
  }

  const char* begin_;
  const char* p_;
  std::string_view file_;
  std::size_t line_number_;
};

void to_log_frame(const LogFrameView& v, LogFrame* out) {
  out->timed = v.timed;
  out->interface_name.assign(v.interface_name.data(), v.interface_name.size());
  out->len8_dlc = v.len8_dlc;
  out->direction = v.direction;
}

// Parses the LF-terminated line at `line` into *out (converted), for the line-at-a-time APIs.
bool parse_terminated_line(const char* line, LogFrame* out, std::string_view file,
                           std::size_t line_number) {
  LineParser parser(line, file, line_number);
  LogFrameView view;
  const char* next = nullptr;
  if (!parser.parse_line(&view, &next)) return false;
  to_log_frame(view, out);
  return true;
}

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
  // The parser needs the line LF-terminated in its buffer: copy it (on the stack when short).
  // An LF inside would end the line early, so it is an error here (one line per call).
  const std::size_t lf = line.find('\n');
  if (lf != std::string_view::npos) {
    throw CandumpParseError(std::string(file), line_number, lf + 1,
                            "one line per call (no LF inside the line)", excerpt(line.substr(lf)));
  }
  constexpr std::size_t kStackLine = 256;
  if (line.size() < kStackLine) {
    std::array<char, kStackLine + kPadding> buf{};
    std::memcpy(buf.data(), line.data(), line.size());
    buf[line.size()] = '\n';
    return parse_terminated_line(buf.data(), out, file, line_number);
  }
  std::string copy(line);
  copy.push_back('\n');
  copy.append(kPadding, '\0');
  return parse_terminated_line(copy.data(), out, file, line_number);
}

CandumpScanner::CandumpScanner(std::string_view text, std::string file_name, ReadOptions options)
    : text_(text), file_name_(std::move(file_name)), options_(options) {
  // The body ends after the last LF that leaves kPadding bytes of text behind it.
  body_end_ = 0;
  if (text_.size() > kPadding) {
    const std::size_t last_lf = text_.rfind('\n', text_.size() - kPadding - 1);
    if (last_lf != std::string_view::npos) body_end_ = last_lf + 1;
  }
  if (body_end_ < text_.size()) {
    tail_.reserve(text_.size() - body_end_ + 1 + kPadding);
    tail_.assign(text_.substr(body_end_));
    if (tail_.back() != '\n') tail_.push_back('\n');  // a last line without LF: give it one
    tail_end_ = tail_.size();
    tail_.append(kPadding, '\0');
  }
}

bool CandumpScanner::next(LogFrameView* out) {
  for (;;) {
    const char* line = nullptr;
    if (!in_tail_ && pos_ < body_end_) {
      line = text_.data() + pos_;
    } else if (!in_tail_ && tail_end_ > 0) {
      in_tail_ = true;
      pos_ = 0;
      line = tail_.data();
    } else if (in_tail_ && pos_ < tail_end_) {
      line = tail_.data() + pos_;
    } else {
      return false;
    }
    const char* const base = in_tail_ ? tail_.data() : text_.data();
    ++line_number_;
    LineParser parser(line, file_name_, line_number_);
    const char* next = nullptr;
    try {
      const bool record = parser.parse_line(out, &next);
      pos_ = static_cast<std::size_t>(next - base);
      if (record) return true;
    } catch (const CandumpParseError& e) {
      if (!options_.skip_malformed) throw;
      pos_ = static_cast<std::size_t>(LineParser::after_line(line) - base);
      ++skipped_count_;
      if (skipped_.size() < options_.max_kept_diagnostics) {
        skipped_.push_back(SkippedLine{e.line(), e.column(), e.what()});
      }
    }
  }
}

CandumpReader::CandumpReader(std::istream& in, std::string file_name, ReadOptions options)
    : in_(in), file_name_(std::move(file_name)), options_(options) {}

bool CandumpReader::next(LogFrame* out) {
  while (std::getline(in_, buffer_)) {
    ++line_number_;
    // getline dropped the LF (there is none inside): put it back, and the padding.
    buffer_.push_back('\n');
    buffer_.append(kPadding, '\0');
    try {
      if (parse_terminated_line(buffer_.data(), out, file_name_, line_number_)) return true;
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

ReadResult read_candump(std::string_view text, const std::string& file_name,
                        const ReadOptions& options) {
  CandumpScanner scanner(text, file_name, options);
  ReadResult result;
  // At most one record per line: one allocation for the frames.
  result.frames.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);
  LogFrameView view;
  while (scanner.next(&view)) {
    result.frames.emplace_back();
    to_log_frame(view, &result.frames.back());
  }
  result.skipped_count = scanner.skipped_count();
  result.skipped = scanner.skipped();
  return result;
}

ReadResult read_candump(std::istream& in, const std::string& file_name,
                        const ReadOptions& options) {
  std::string text;
  std::array<char, 1 << 16> chunk;  // NOLINT(cppcoreguidelines-pro-type-member-init)
  while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0) {
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error(file_name + ": read error");
  return read_candump(std::string_view(text), file_name, options);
}

std::string read_text_file(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw std::runtime_error(path + ": cannot open candump log for reading");
  // A folder opens for reading on Linux and its "size" is no size: named, not a length_error
  // ("basic_string::_M_create") from the reserve below.
  struct stat st {};
  if (::fstat(::fileno(f.get()), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw std::runtime_error(path + ":0: a folder, not a CAN log (candump, ASC or BLF)");
  }
  std::string text;
  if (std::fseek(f.get(), 0, SEEK_END) == 0) {  // size hint; pipes are read to EOF below
    const long size = std::ftell(f.get());
    if (size > 0) text.reserve(static_cast<std::size_t>(size));
    std::rewind(f.get());
  }
  std::array<char, 1 << 16> chunk;  // NOLINT(cppcoreguidelines-pro-type-member-init)
  for (;;) {
    const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), f.get());
    text.append(chunk.data(), n);
    if (n < chunk.size()) break;
  }
  if (std::ferror(f.get()) != 0) throw std::runtime_error(path + ": read error");
  return text;
}

ReadResult read_candump_file(const std::string& path, const ReadOptions& options) {
  const std::string text = read_text_file(path);
  return read_candump(std::string_view(text), path, options);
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
