// The Vector ASC reader as it was before the zero-copy AscScanner (commit bc0726f,
// tools/canlog/vector_log.cpp: split_ws into a word vector per line, std::from_chars, the
// interface name formatted per frame), kept verbatim as an independent second implementation:
// tests/canlog/asc_agreement_test.cpp checks that the production reader accepts the same
// lines, gives the same frames, and fails on the same lines with the same message. Test-only.
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "canlog/vector_log.hpp"

namespace sideslip::canlog::reference_asc {
namespace detail {

inline bool starts_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(0, p.size()) == p;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// The words of s into *out (cleared first): a reader passes the same vector for every line,
// so after the first lines no line allocates.
inline void split_ws(std::string_view s, std::vector<std::string_view>* out) {
  out->clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out->push_back(s.substr(b, i - b));
  }
}

inline std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  split_ws(s, &out);
  return out;
}

inline bool parse_u64(std::string_view s, int base, std::uint64_t* v) {
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Seconds with up to 9 fractional digits -> microseconds (truncated), without floating point.
inline bool parse_seconds_us(std::string_view s, std::int64_t* us) {
  const std::size_t dot = s.find('.');
  std::uint64_t whole = 0;
  if (!parse_u64(s.substr(0, dot), 10, &whole) || whole > 1000000000000ULL) return false;
  std::uint64_t frac_us = 0;
  if (dot != std::string_view::npos) {
    const std::string_view frac = s.substr(dot + 1);
    if (frac.empty() || frac.size() > 9) return false;
    for (std::size_t i = 0; i < 6; ++i) {
      const char c = i < frac.size() ? frac[i] : '0';
      if (c < '0' || c > '9') return false;
      frac_us = frac_us * 10U + static_cast<std::uint64_t>(c - '0');
    }
    for (std::size_t i = 6; i < frac.size(); ++i) {
      if (frac[i] < '0' || frac[i] > '9') return false;
    }
  }
  *us = static_cast<std::int64_t>(whole * 1000000ULL + frac_us);
  return true;
}

inline std::string interface_for_channel(std::uint64_t channel_1_based) {
  return fmt::format("can{}", channel_1_based == 0 ? 0 : channel_1_based - 1);
}

inline std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? static_cast<unsigned>(-3) : 9U)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// "Wed Dec 16 05:03:30.955 pm 2026" (CANoe, python-can; am/pm optional, milliseconds optional)
// -> microseconds since the epoch, the date taken as UTC. False if it does not parse.
inline bool parse_asc_date(std::string_view text, std::int64_t* us) {
  static const char* const kMonths[] = {"jan", "feb", "mar", "apr", "may", "jun",
                                        "jul", "aug", "sep", "oct", "nov", "dec"};
  const std::vector<std::string_view> w = split_ws(text);
  if (w.size() < 5) return false;
  unsigned month = 0;
  for (unsigned i = 0; i < 12; ++i) {
    if (w[1].size() == 3 && std::tolower(static_cast<unsigned char>(w[1][0])) == kMonths[i][0] &&
        std::tolower(static_cast<unsigned char>(w[1][1])) == kMonths[i][1] &&
        std::tolower(static_cast<unsigned char>(w[1][2])) == kMonths[i][2]) {
      month = i + 1;
    }
  }
  std::uint64_t day = 0;
  std::uint64_t year = 0;
  if (month == 0 || !parse_u64(w[2], 10, &day) || day < 1 || day > 31) return false;
  const std::string_view clock = w[3];
  std::uint64_t hh = 0;
  std::uint64_t mm = 0;
  std::int64_t sec_us = 0;
  if (clock.size() < 8 || clock[2] != ':' || clock[5] != ':' ||
      !parse_u64(clock.substr(0, 2), 10, &hh) || !parse_u64(clock.substr(3, 2), 10, &mm) ||
      !parse_seconds_us(clock.substr(6), &sec_us) || hh > 23 || mm > 59) {
    return false;
  }
  std::size_t year_index = 4;
  if (w[4].size() == 2) {  // am / pm
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(w[4][0])));
    if (hh < 1 || hh > 12 || (c != 'a' && c != 'p')) return false;
    hh = (hh % 12U) + (c == 'p' ? 12U : 0U);
    year_index = 5;
  }
  if (w.size() <= year_index || !parse_u64(w[year_index], 10, &year) || year < 1970 ||
      year > 9999) {
    return false;
  }
  const std::int64_t days =
      days_from_civil(static_cast<std::int64_t>(year), month, static_cast<unsigned>(day));
  *us = ((days * 24 + static_cast<std::int64_t>(hh)) * 60 + static_cast<std::int64_t>(mm)) *
            60000000LL +
        sec_us;
  return true;
}

class AscReader {
 public:
  AscReader(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  ReadResult run() {
    ReadResult result;
    std::size_t pos = 0;
    std::size_t line_no = 0;
    while (pos < text_.size()) {
      std::size_t end = text_.find('\n', pos);
      if (end == std::string_view::npos) end = text_.size();
      ++line_no;
      line(trim(text_.substr(pos, end - pos)), line_no, &result);
      pos = end + 1;
    }
    return result;
  }

 private:
  [[noreturn]] void fail(std::size_t line_no, const std::string& what) const {
    throw LogParseError(fmt::format("{}:{}: {}", file_, line_no, what), line_no, 0);
  }

  void line(std::string_view s, std::size_t line_no, ReadResult* result) {
    if (s.empty() || starts_with(s, "//")) return;
    // The measurement start (absolute time base of the relative frame times): the
    // "Begin Triggerblock <date>" line, else the "date <date>" header line.
    if (starts_with(s, "Begin Triggerblock ")) {
      std::int64_t base = 0;
      if (parse_asc_date(s.substr(19), &base)) base_us_ = base;
      return;
    }
    if (starts_with(s, "date ")) {
      std::int64_t base = 0;
      if (!have_frames_ && parse_asc_date(s.substr(5), &base)) base_us_ = base;
      return;
    }
    if (starts_with(s, "base ")) {
      split_ws(s, &words_);
      const std::vector<std::string_view>& w = words_;
      for (std::size_t i = 0; i + 1 < w.size(); ++i) {
        if (w[i] == "base") base_ = w[i + 1] == "dec" ? 10 : 16;
        if (w[i] == "timestamps") relative_ = w[i + 1] == "relative";
      }
      return;
    }
    split_ws(s, &words_);
    const std::vector<std::string_view>& w = words_;
    // The grammar's "starts like a CAN frame": <channel> <id> <Rx|Tx> d|r, or CANFD <channel>
    // <Rx|Tx>, after the time.
    const auto frame_shape = [&] {
      std::uint64_t number = 0;
      if (w.size() < 5) return false;
      const bool direction = w[3] == "Rx" || w[3] == "Tx";
      if (w[1] == "CANFD") return parse_u64(w[2], 10, &number) && direction;
      std::string_view id = w[2];
      if (!id.empty() && (id.back() == 'x' || id.back() == 'X')) id.remove_suffix(1);
      return parse_u64(w[1], 10, &number) && parse_u64(id, base_, &number) && direction &&
             (w[4] == "d" || w[4] == "r");
    };
    std::int64_t t_us = 0;
    if (w.size() < 3 || !parse_seconds_us(w[0], &t_us)) {
      if (frame_shape()) fail(line_no, fmt::format("expected a time in seconds, got '{}'", w[0]));
      return;  // header/statistics lines
    }
    if (relative_) {
      last_us_ += t_us;
      t_us = last_us_;
    }
    t_us += base_us_;
    if (w[1] == "CANFD") {
      fd_frame(w, t_us, line_no, result);
      return;
    }
    std::uint64_t channel = 0;
    if (!parse_u64(w[1], 10, &channel)) {
      std::string_view id = w.size() > 2 ? w[2] : std::string_view{};
      if (!id.empty() && (id.back() == 'x' || id.back() == 'X')) id.remove_suffix(1);
      std::uint64_t number = 0;
      if (w.size() >= 5 && parse_u64(id, base_, &number) && (w[3] == "Rx" || w[3] == "Tx") &&
          (w[4] == "d" || w[4] == "r")) {
        fail(line_no, fmt::format("expected a channel number, got '{}'", w[1]));
      }
      return;  // other events ("Start of measurement", ...)
    }
    if (w[2] == "ErrorFrame") {
      ++result->skipped_count;
      return;
    }
    if (w.size() < 5 || (w[3] != "Rx" && w[3] != "Tx")) {
      std::string_view id = w.size() > 2 ? w[2] : std::string_view{};
      if (!id.empty() && (id.back() == 'x' || id.back() == 'X')) id.remove_suffix(1);
      std::uint64_t number = 0;
      if (w.size() >= 5 && w[3] != "TxRq" && parse_u64(id, base_, &number) &&
          (w[4] == "d" || w[4] == "r")) {
        fail(line_no, fmt::format("expected Rx or Tx after the ID, got '{}'", w[3]));
      }
      return;  // statistics, J1939, ...
    }
    LogFrame f;
    f.timed.timestamp_us = t_us;
    f.interface_name = interface_for_channel(channel);
    f.direction = w[3] == "Rx" ? Direction::rx : Direction::tx;
    parse_id(w[2], &f.timed.frame, line_no);
    if (w[4] == "r") {
      f.timed.frame.remote = true;
      std::uint64_t dlc = 0;
      if (w.size() > 5 && parse_u64(w[5], base_, &dlc) && dlc <= 8) {
        f.timed.frame.len = static_cast<std::uint8_t>(dlc);
      }
    } else if (w[4] == "d") {
      std::uint64_t dlc = 0;
      if (w.size() < 6 || !parse_u64(w[5], 16, &dlc) || dlc > 15) fail(line_no, "expected a DLC");
      const std::size_t len = std::min<std::size_t>(dlc, 8);
      if (w.size() < 6 + len) {
        fail(line_no, fmt::format("DLC {} but {} data bytes", dlc, w.size() - 6));
      }
      f.timed.frame.len = static_cast<std::uint8_t>(len);
      for (std::size_t i = 0; i < len; ++i) f.timed.frame.data[i] = parse_byte(w[6 + i], line_no);
      if (dlc > 8) f.len8_dlc = static_cast<std::uint8_t>(dlc);
    } else {
      fail(line_no, fmt::format("expected 'd' or 'r' after the direction, got '{}'", w[4]));
    }
    result->frames.push_back(std::move(f));
    have_frames_ = true;
  }

  void fd_frame(const std::vector<std::string_view>& w, std::int64_t t_us, std::size_t line_no,
                ReadResult* result) {
    // t CANFD ch dir id [name] brs esi dlc len bytes...
    std::uint64_t channel = 0;
    if (w.size() < 9 || !parse_u64(w[2], 10, &channel) || (w[3] != "Rx" && w[3] != "Tx")) {
      fail(line_no, "expected 'CANFD <channel> <Rx|Tx> <id> ...'");
    }
    LogFrame f;
    f.timed.timestamp_us = t_us;
    f.interface_name = interface_for_channel(channel);
    f.direction = w[3] == "Rx" ? Direction::rx : Direction::tx;
    parse_id(w[4], &f.timed.frame, line_no);
    std::size_t i = 5;
    if (w[i] != "0" && w[i] != "1") ++i;  // symbolic name
    std::uint64_t brs = 0;
    std::uint64_t esi = 0;
    std::uint64_t dlc = 0;
    std::uint64_t len = 0;
    if (w.size() < i + 4 || !parse_u64(w[i], 10, &brs) || !parse_u64(w[i + 1], 10, &esi) ||
        !parse_u64(w[i + 2], 16, &dlc) || !parse_u64(w[i + 3], 10, &len) || brs > 1 || esi > 1 ||
        dlc > 15 || len > 64) {
      fail(line_no, "expected '<brs> <esi> <dlc> <data length>' in a CANFD line");
    }
    i += 4;
    if (w.size() < i + len) fail(line_no, fmt::format("data length {} but fewer bytes", len));
    f.timed.frame.fd = true;
    f.timed.frame.len = static_cast<std::uint8_t>(len);
    f.timed.frame.fd_flags = static_cast<std::uint8_t>((brs != 0 ? hal::kCanFdFlagBrs : 0U) |
                                                       (esi != 0 ? hal::kCanFdFlagEsi : 0U));
    for (std::size_t k = 0; k < len; ++k) f.timed.frame.data[k] = parse_byte(w[i + k], line_no);
    result->frames.push_back(std::move(f));
  }

  void parse_id(std::string_view s, hal::CanFrame* frame, std::size_t line_no) const {
    bool extended = false;
    if (!s.empty() && (s.back() == 'x' || s.back() == 'X')) {
      extended = true;
      s.remove_suffix(1);
    }
    std::uint64_t id = 0;
    if (!parse_u64(s, base_, &id) || id > (extended ? hal::kCanExtendedIdMask : 0x7FFU)) {
      fail(line_no, fmt::format("bad CAN ID '{}'", s));
    }
    frame->id = static_cast<std::uint32_t>(id);
    frame->extended = extended;
  }

  std::uint8_t parse_byte(std::string_view s, std::size_t line_no) const {
    std::uint64_t v = 0;
    if (!parse_u64(s, base_, &v) || v > 255) fail(line_no, fmt::format("bad data byte '{}'", s));
    return static_cast<std::uint8_t>(v);
  }

  std::string_view text_;
  const std::string& file_;
  int base_{16};
  bool relative_{false};
  bool have_frames_{false};
  std::int64_t last_us_{0};
  std::int64_t base_us_{0};
  std::vector<std::string_view> words_;  // the current line's words (split_ws), reused
};

}  // namespace detail

inline ReadResult read_asc(std::string_view text, const std::string& file_name) {
  return detail::AscReader(text, file_name).run();
}

}  // namespace sideslip::canlog::reference_asc
