// Vector ASC / BLF logs. Formats: see vector_log.hpp.
#include "canlog/vector_log.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <ostream>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace sideslip::canlog {

namespace {

// ---------------------------------------------------------------- shared helpers

bool starts_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(0, p.size()) == p;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// The words of s into *out (cleared first): a reader passes the same vector for every line,
// so after the first lines no line allocates.
void split_ws(std::string_view s, std::vector<std::string_view>* out) {
  out->clear();
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t') ++i;
    if (i > b) out->push_back(s.substr(b, i - b));
  }
}

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  split_ws(s, &out);
  return out;
}

// Digit values by table lookup (-1: not a hex digit): one load per byte.
constexpr std::array<std::int8_t, 256> make_digit_table() {
  std::array<std::int8_t, 256> t{};
  for (std::size_t c = 0; c < 256; ++c) t[c] = -1;
  for (std::size_t c = '0'; c <= '9'; ++c) t[c] = static_cast<std::int8_t>(c - '0');
  for (std::size_t c = 'A'; c <= 'F'; ++c) t[c] = static_cast<std::int8_t>(c - 'A' + 10);
  for (std::size_t c = 'a'; c <= 'f'; ++c) t[c] = static_cast<std::int8_t>(c - 'a' + 10);
  return t;
}
constexpr std::array<std::int8_t, 256> kDigit = make_digit_table();

int digit(char c) {
  return kDigit[static_cast<unsigned char>(c)];
}

// What std::from_chars(s, v, base) accepts when it must consume all of s (base 10 or 16): one
// or more digits of the base, no sign, no prefix, the value within 64 bits. *v is written only
// on success.
bool parse_u64(std::string_view s, int base, std::uint64_t* v) {
  if (s.empty()) return false;
  const auto b = static_cast<std::uint64_t>(base);
  std::uint64_t acc = 0;
  for (const char c : s) {
    const int d = digit(c);
    if (d < 0 || d >= base) return false;
    if (__builtin_mul_overflow(acc, b, &acc) ||
        __builtin_add_overflow(acc, static_cast<std::uint64_t>(d), &acc)) {
      return false;  // out of range
    }
  }
  *v = acc;
  return true;
}

// Seconds with up to 9 fractional digits -> microseconds (truncated), without floating point.
bool parse_seconds_us(std::string_view s, std::int64_t* us) {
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

std::uint8_t fd_dlc_to_len(std::uint32_t dlc) {
  static constexpr std::array<std::uint8_t, 16> kLen{0, 1,  2,  3,  4,  5,  6,  7,
                                                     8, 12, 16, 20, 24, 32, 48, 64};
  return kLen[dlc & 0xFU];
}

std::uint8_t len_to_fd_dlc(std::uint8_t len) {
  if (len <= 8) return len;
  if (len <= 12) return 9;
  if (len <= 16) return 10;
  if (len <= 20) return 11;
  if (len <= 24) return 12;
  if (len <= 32) return 13;
  if (len <= 48) return 14;
  return 15;
}

std::string interface_for_channel(std::uint64_t channel_1_based) {
  return fmt::format("can{}", channel_1_based == 0 ? 0 : channel_1_based - 1);
}

std::uint64_t channel_for_interface(const std::string& name) {
  std::size_t i = name.size();
  while (i > 0 && std::isdigit(static_cast<unsigned char>(name[i - 1])) != 0) --i;
  std::uint64_t n = 0;
  if (i == name.size() || !parse_u64(std::string_view(name).substr(i), 10, &n)) return 1;
  return n + 1;
}

std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d);

// "Wed Dec 16 05:03:30.955 pm 2026" (CANoe, python-can; am/pm optional, milliseconds optional)
// -> microseconds since the epoch, the date taken as UTC. False if it does not parse.
bool parse_asc_date(std::string_view text, std::int64_t* us) {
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

// ---------------------------------------------------------------- ASC: see AscScanner below

// ---------------------------------------------------------------- BLF

constexpr std::size_t kFileHeaderMin = 144;
constexpr std::size_t kObjBase = 16;
constexpr std::uint32_t kLogContainer = 10;
constexpr std::uint32_t kCanMessage = 1;
constexpr std::uint32_t kCanMessage2 = 86;
constexpr std::uint32_t kCanFdMessage = 100;
constexpr std::uint32_t kCanFdMessage64 = 101;
// Error events (CAN_ERROR, CAN_ERROR_EXT, CAN_FD_ERROR_64): counted, as ASC's ErrorFrame lines.
constexpr std::uint32_t kCanError = 2;
constexpr std::uint32_t kCanErrorExt = 73;
constexpr std::uint32_t kCanFdError64 = 104;
constexpr std::uint32_t kMaxContainer = 64U << 20U;  // uncompressed bytes per container

std::uint16_t u16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8U));
}
std::uint32_t u32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}
std::uint64_t u64(const unsigned char* p) {
  return static_cast<std::uint64_t>(u32(p)) | (static_cast<std::uint64_t>(u32(p + 4)) << 32U);
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? static_cast<unsigned>(-3) : 9U)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

class BlfReader {
 public:
  BlfReader(std::string_view bytes, const std::string& file)
      : p_(reinterpret_cast<const unsigned char*>(bytes.data())), n_(bytes.size()), file_(file) {}

  ReadResult run() {
    if (n_ < kFileHeaderMin || std::memcmp(p_, "LOGG", 4) != 0) {
      fail(0, n_ < 4 ? "file shorter than the BLF signature" : "no \"LOGG\" BLF file header");
    }
    const std::uint32_t header_size = u32(p_ + 4);
    if (header_size < kFileHeaderMin || header_size > n_) {
      fail(4, fmt::format("file header size {} outside 144..{}", header_size, n_));
    }
    start_us_ = systemtime_us(p_ + 40);  // start_timestamp: after 4s L 8B Q Q L L = 40 bytes
    std::size_t pos = header_size;
    while (pos < n_) {
      if (n_ - pos < kObjBase) fail(pos, "truncated object header");
      if (std::memcmp(p_ + pos, "LOBJ", 4) != 0) fail(pos, "expected \"LOBJ\" object signature");
      const std::uint32_t size = u32(p_ + pos + 8);
      const std::uint32_t type = u32(p_ + pos + 12);
      if (size < kObjBase) fail(pos + 8, fmt::format("object size {} below 16", size));
      if (size > n_ - pos) {
        fail(pos + 8, fmt::format("object of {} bytes runs past the end of the file ({} left)",
                                  size, n_ - pos));
      }
      if (type == kLogContainer) {
        container(pos, size);
      } else {
        object(p_ + pos, size, pos, 0);
      }
      pos += size;
      pos += std::min<std::size_t>(size % 4U, n_ - pos);  // padding (python-can writes it)
    }
    if (!tail_.empty()) {
      fail(last_container_, fmt::format("{} bytes of a truncated object at the end of the last "
                                        "container",
                                        tail_.size()));
    }
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(std::size_t offset, const std::string& what) const {
    throw LogParseError(fmt::format("{}: byte offset {}: {}", file_, offset, what), 0, offset);
  }

  std::int64_t systemtime_us(const unsigned char* st) const {
    const unsigned year = u16(st);
    const unsigned month = u16(st + 2);
    const unsigned day = u16(st + 6);
    const unsigned hour = u16(st + 8);
    const unsigned minute = u16(st + 10);
    const unsigned second = u16(st + 12);
    const unsigned ms = u16(st + 14);
    if (year == 0 || month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 ||
        second > 60 || ms > 999) {
      return 0;  // no (or an invalid) start time: timestamps are relative
    }
    const std::int64_t days = days_from_civil(year, month, day);
    return ((days * 24 + hour) * 60 + minute) * 60000000LL + second * 1000000LL + ms * 1000LL;
  }

  void container(std::size_t pos, std::uint32_t size) {
    last_container_ = pos;
    if (size < kObjBase + 16) fail(pos + 8, "LOG_CONTAINER smaller than its 32-byte header");
    const unsigned char* c = p_ + pos + kObjBase;
    const std::uint16_t method = u16(c);
    const std::uint32_t uncompressed = u32(c + 8);
    const unsigned char* data = c + 16;
    const std::size_t data_size = size - kObjBase - 16;
    std::string plain;
    if (method == 0) {
      plain.assign(reinterpret_cast<const char*>(data), data_size);
    } else if (method == 2) {
      if (uncompressed > kMaxContainer) {
        fail(pos + kObjBase + 8, fmt::format("container claims {} uncompressed bytes (limit {})",
                                             uncompressed, kMaxContainer));
      }
      plain.resize(uncompressed);
      uLongf out_len = uncompressed;
      const int rc = uncompress(reinterpret_cast<Bytef*>(plain.data()), &out_len, data,
                                static_cast<uLong>(data_size));
      if (rc != Z_OK) {
        fail(pos + kObjBase + 16, fmt::format("zlib error {} in the container data", rc));
      }
      if (out_len != uncompressed) {
        fail(pos + kObjBase + 8, fmt::format("container data inflates to {} bytes, header says {}",
                                             out_len, uncompressed));
      }
    } else {
      fail(pos + kObjBase, fmt::format("unknown container compression method {}", method));
    }
    tail_ += plain;
    inner(pos);
  }

  // Objects inside the concatenated container data; an object cut at the end of a container
  // continues in the next one.
  void inner(std::size_t container_pos) {
    const auto* d = reinterpret_cast<const unsigned char*>(tail_.data());
    const std::size_t n = tail_.size();
    std::size_t pos = 0;
    while (true) {
      // Padding between objects: the next "LOBJ" starts within 8 bytes (python-can's rule).
      std::size_t found = n;
      for (std::size_t k = pos; k < std::min(pos + 8, n) && k + 4 <= n; ++k) {
        if (std::memcmp(d + k, "LOBJ", 4) == 0) {
          found = k;
          break;
        }
      }
      if (found == n) {
        if (n - pos >= 8 + 4) fail(container_pos, "no \"LOBJ\" signature inside the container");
        break;  // padding or a signature cut by the container end
      }
      pos = found;
      if (n - pos < kObjBase) break;
      const std::uint32_t size = u32(d + pos + 8);
      if (size < kObjBase) {
        fail(container_pos,
             fmt::format("object size {} below 16 (container data offset {})", size, pos));
      }
      if (size > n - pos) {
        if (size > kMaxContainer) {
          fail(container_pos, fmt::format("object size {} (container data offset {})", size, pos));
        }
        break;  // continues in the next container
      }
      object(d + pos, size, container_pos, pos);
      pos += size;
    }
    tail_.erase(0, pos);
  }

  void object(const unsigned char* o, std::uint32_t size, std::size_t file_pos,
              std::size_t inner_pos) {
    const std::uint16_t header_version = u16(o + 6);
    const std::uint32_t type = u32(o + 12);
    if (type == kCanError || type == kCanErrorExt || type == kCanFdError64) {
      ++result_.skipped_count;
      return;
    }
    if (type != kCanMessage && type != kCanMessage2 && type != kCanFdMessage &&
        type != kCanFdMessage64) {
      return;
    }
    std::size_t header = 0;
    if (header_version == 1) {
      header = kObjBase + 16;
    } else if (header_version == 2) {
      header = kObjBase + 24;
    } else {
      return;  // unknown header version: passed over, as python-can does
    }
    const auto need = [&](std::size_t bytes) {
      if (size < header + bytes) {
        fail(file_pos, fmt::format("object type {} of {} bytes too small for its {}-byte body "
                                   "(container data offset {})",
                                   type, size, header + bytes, inner_pos));
      }
    };
    need(0);
    const std::uint32_t flags = u32(o + kObjBase);
    const std::uint64_t ts = u64(o + kObjBase + 8);  // same offset in header v1 and v2
    const std::uint64_t ts_us = flags == 1U ? ts * 10U : ts / 1000U;
    if (ts_us > static_cast<std::uint64_t>(INT64_MAX / 2)) {
      fail(file_pos, "object timestamp out of range");
    }
    const unsigned char* b = o + header;
    LogFrame f;
    f.timed.timestamp_us = start_us_ + static_cast<std::int64_t>(ts_us);
    hal::CanFrame& fr = f.timed.frame;
    // An ID the frame cannot have, or a DLC outside the 4-bit field, is a corrupt object: named
    // with its offset, not masked (a standard 0x923 read as 0x123, a DLC of 200 as 8).
    const auto set_id = [&](std::uint32_t id) {
      fr.extended = (id & 0x80000000U) != 0;
      const std::uint32_t raw = id & 0x7FFFFFFFU;
      if (raw > (fr.extended ? hal::kCanExtendedIdMask : 0x7FFU)) {
        fail(file_pos,
             fmt::format("{} CAN ID 0x{:X} above 0x{:X}", fr.extended ? "extended" : "standard",
                         raw, fr.extended ? hal::kCanExtendedIdMask : 0x7FFU));
      }
      fr.id = raw;
    };
    const auto check_dlc = [&](unsigned dlc) {
      if (dlc > 15) fail(file_pos, fmt::format("DLC {} (a CAN DLC is 0..15)", dlc));
    };
    // CAN FD carries 0..8, 12, 16, 20, 24, 32, 48 or 64 bytes: 10 valid bytes is no FD frame.
    const auto check_fd_len = [&](std::uint8_t len) {
      if (fr.fd && len != fd_dlc_to_len(len_to_fd_dlc(len))) {
        fail(file_pos, fmt::format("CAN FD object with {} valid bytes (not a CAN FD length)", len));
      }
    };
    if (type == kCanMessage || type == kCanMessage2) {
      need(16);
      const std::uint16_t channel = u16(b);
      const std::uint8_t msg_flags = b[2];
      const std::uint8_t dlc = b[3];
      const std::uint32_t id = u32(b + 4);
      f.interface_name = interface_for_channel(channel);
      f.direction = (msg_flags & 0x1U) != 0 ? Direction::tx : Direction::rx;
      set_id(id);
      check_dlc(dlc);
      fr.remote = (msg_flags & 0x80U) != 0;
      fr.len = static_cast<std::uint8_t>(std::min<unsigned>(dlc, 8));
      if (!fr.remote) std::memcpy(fr.data, b + 8, fr.len);
      if (dlc > 8 && dlc <= 15 && !fr.remote) f.len8_dlc = dlc;
    } else if (type == kCanFdMessage) {
      need(84);
      const std::uint16_t channel = u16(b);
      const std::uint8_t msg_flags = b[2];
      const std::uint8_t dlc = b[3];
      const std::uint32_t id = u32(b + 4);
      const std::uint8_t fd_flags = b[13];
      const std::uint8_t valid = b[14];
      if (valid > 64) fail(file_pos, fmt::format("CAN FD object with {} valid bytes", valid));
      f.interface_name = interface_for_channel(channel);
      f.direction = (msg_flags & 0x1U) != 0 ? Direction::tx : Direction::rx;
      set_id(id);
      check_dlc(dlc);
      fr.fd = (fd_flags & 0x1U) != 0;
      fr.remote = !fr.fd && (msg_flags & 0x80U) != 0;
      fr.fd_flags = static_cast<std::uint8_t>(((fd_flags & 0x2U) != 0 ? hal::kCanFdFlagBrs : 0U) |
                                              ((fd_flags & 0x4U) != 0 ? hal::kCanFdFlagEsi : 0U));
      if (!fr.fd) fr.fd_flags = 0;
      const std::uint8_t len = fr.fd ? std::min(valid, fd_dlc_to_len(dlc))
                                     : static_cast<std::uint8_t>(std::min<unsigned>(valid, 8));
      check_fd_len(len);
      fr.len = len;
      if (!fr.remote) std::memcpy(fr.data, b + 20, len);
    } else {  // kCanFdMessage64
      need(40);
      const std::uint8_t channel = b[0];
      const std::uint8_t dlc = b[1];
      const std::uint8_t valid = b[2];
      const std::uint32_t id = u32(b + 4);
      const std::uint32_t fd_flags = u32(b + 12);
      const std::uint8_t direction = b[34];
      if (valid > 64) fail(file_pos, fmt::format("CAN FD object with {} valid bytes", valid));
      need(40U + valid);
      f.interface_name = interface_for_channel(channel);
      f.direction = direction != 0 ? Direction::tx : Direction::rx;
      set_id(id);
      check_dlc(dlc);
      fr.fd = (fd_flags & 0x1000U) != 0;
      fr.remote = !fr.fd && (fd_flags & 0x10U) != 0;
      if (fr.fd) {
        fr.fd_flags =
            static_cast<std::uint8_t>(((fd_flags & 0x2000U) != 0 ? hal::kCanFdFlagBrs : 0U) |
                                      ((fd_flags & 0x4000U) != 0 ? hal::kCanFdFlagEsi : 0U));
      }
      const std::uint8_t len = fr.fd ? std::min(valid, fd_dlc_to_len(dlc))
                                     : static_cast<std::uint8_t>(std::min<unsigned>(valid, 8));
      check_fd_len(len);
      fr.len = len;
      if (!fr.remote) std::memcpy(fr.data, b + 40, len);
    }
    result_.frames.push_back(std::move(f));
  }

  const unsigned char* p_;
  std::size_t n_;
  const std::string& file_;
  std::int64_t start_us_{0};
  std::string tail_;
  std::size_t last_container_{0};
  ReadResult result_;
};

// ---------------------------------------------------------------- ASC writer

std::string asc_date(std::int64_t us) {
  static const char* const kDays[] = {"Thu", "Fri", "Sat", "Sun", "Mon", "Tue", "Wed"};
  static const char* const kMonths[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                        "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  const std::int64_t secs = us >= 0 ? us / 1000000 : 0;
  std::int64_t days = secs / 86400;
  const std::int64_t rem = secs % 86400;
  const char* wday = kDays[days % 7];
  // civil_from_days (H. Hinnant)
  days += 719468;
  const std::int64_t era = days / 146097;
  const auto doe = static_cast<unsigned>(days - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  const unsigned d = doy - (153 * mp + 2) / 5 + 1;
  const unsigned m = mp < 10 ? mp + 3 : mp - 9;
  const std::int64_t y = static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2 ? 1 : 0);
  const auto hour = static_cast<int>(rem / 3600);
  const int h12 = hour % 12 == 0 ? 12 : hour % 12;
  return fmt::format("{} {} {:02d} {:02d}:{:02d}:{:02d}.{:03d} {} {}", wday, kMonths[m - 1], d, h12,
                     static_cast<int>(rem / 60 % 60), static_cast<int>(rem % 60),
                     static_cast<int>(us >= 0 ? us / 1000 % 1000 : 0), hour < 12 ? "am" : "pm", y);
}

}  // namespace

// ---------------------------------------------------------------- ASC

constexpr bool kBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

// The words of one (trimmed) line: the first kMax of them, split when the line is read, from a
// bit mask of its separators (' ' and '\t' only) made 8 bytes at a time -- no branch per byte.
// has(n) is the old reader's w.size() >= n over the whole line (every caller asks for at most
// a CAN FD line's 10 fields + 64 data bytes), count() the number of words (exact below kMax).
class AscScanner::Words {
 public:
  static constexpr std::size_t kMax = 80;

  explicit Words(std::string_view s) { split(s.data(), s.data() + s.size()); }

  bool has(std::size_t n) const noexcept { return n_ >= n; }
  std::size_t count() const noexcept { return n_; }
  std::string_view operator[](std::size_t i) const noexcept {  // i < count()
    return std::string_view(w_[i].p, w_[i].n);
  }

  static constexpr std::uint64_t kOnes = 0x0101010101010101ULL;
  static constexpr std::uint64_t kHigh = 0x8080808080808080ULL;
  static constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7FULL;
  // High bit of each byte of x that is zero (exact per byte: no carry between bytes).
  static std::uint64_t zero_bytes(std::uint64_t x) { return ~(((x & kLow7) + kLow7) | x) & kHigh; }
  // Bit i set when byte i of the 8 at p is a separator.
  static std::uint64_t separators8(const char* p) {
    std::uint64_t x = 0;
    std::memcpy(&x, p, sizeof x);
    if constexpr (kBigEndian) x = __builtin_bswap64(x);  // byte 0 in the low bits
    const std::uint64_t high = zero_bytes(x ^ (kOnes * ' ')) | zero_bytes(x ^ (kOnes * '\t'));
    // The high bit of byte k (bit 8k+7) to bit 56+k, no two products overlapping.
    return (high >> 7U) * 0x0102040810204080ULL >> 56U;
  }

 private:
  void split(const char* b, const char* e) {
    bool in_word = false;  // the byte before the block is part of a word
    const char* start = b;
    for (const char* block = b; block < e; block += 64) {
      const auto len = static_cast<std::size_t>(std::min<std::ptrdiff_t>(e - block, 64));
      std::uint64_t sep = 0;
      std::size_t i = 0;
      for (; i + 8 <= len; i += 8) sep |= separators8(block + i) << i;
      for (; i < len; ++i) {
        if (block[i] == ' ' || block[i] == '\t') sep |= std::uint64_t{1} << i;
      }
      if (len < 64) sep |= ~std::uint64_t{0} << len;  // past the end: ends the last word
      const std::uint64_t word = ~sep;
      const std::uint64_t prev = (word << 1U) | (in_word ? 1U : 0U);
      std::uint64_t edges = (word & ~prev) | (sep & prev);  // word starts and word ends, in turn
      while (edges != 0) {
        const char* at = block + __builtin_ctzll(edges);
        edges &= edges - 1;
        if (!in_word) {
          start = at;
          in_word = true;
        } else {
          in_word = false;
          if (n_ == kMax) return;
          w_[n_++] = Span{start, static_cast<std::size_t>(at - start)};
        }
      }
    }
    if (in_word && n_ < kMax) w_[n_++] = Span{start, static_cast<std::size_t>(e - start)};
  }

  struct Span {  // trivial, so that the array below is not cleared for every line
    const char* p;
    std::size_t n;
  };
  std::size_t n_{0};
  Span w_[kMax];  // NOLINT(cppcoreguidelines-pro-type-member-init,*-avoid-c-arrays): [0, n_) set
};

// s == lit with the literal's length known at compile time (an inlined compare, no memcmp call).
template <std::size_t N>
bool is(std::string_view s, const char (&lit)[N]) {
  return s.size() == N - 1 && std::memcmp(s.data(), lit, N - 1) == 0;
}

AscScanner::AscScanner(std::string_view text, std::string file_name)
    : text_(text), file_name_(std::move(file_name)) {}

void AscScanner::fail(const std::string& what) const {
  throw LogParseError(fmt::format("{}:{}: {}", file_name_, line_number_, what), line_number_, 0);
}

std::string_view AscScanner::interface_for_channel(std::uint64_t channel_1_based) {
  if (last_name_.empty() || channel_1_based != last_channel_) {
    auto it = names_.find(channel_1_based);
    if (it == names_.end()) {
      it = names_
               .emplace(channel_1_based,
                        fmt::format("can{}", channel_1_based == 0 ? 0 : channel_1_based - 1))
               .first;
    }
    last_channel_ = channel_1_based;
    last_name_ = it->second;  // the map's nodes do not move: the view stays valid
  }
  return last_name_;
}

bool AscScanner::next(LogFrameView* out) {
  const char* const data = text_.data();
  const std::size_t size = text_.size();
  while (pos_ < size) {
    const void* lf = std::memchr(data + pos_, '\n', size - pos_);
    const std::size_t end =
        lf == nullptr ? size : static_cast<std::size_t>(static_cast<const char*>(lf) - data);
    const std::string_view raw(data + pos_, end - pos_);
    pos_ = end + 1;
    ++line_number_;
    if (line(trim(raw), out)) return true;
  }
  return false;
}

bool AscScanner::line(std::string_view s, LogFrameView* out) {
  if (s.empty()) return false;
  // Only "//", "Begin Triggerblock ", "date " and "base " lines are headers: a frame line
  // (starting with its time) passes the four tests below on its first byte.
  const char c0 = s[0];
  const bool header = c0 == '/' || c0 == 'B' || c0 == 'd' || c0 == 'b';
  if (header && starts_with(s, "//")) return false;
  // The measurement start (absolute time base of the relative frame times): the
  // "Begin Triggerblock <date>" line, else the "date <date>" header line.
  if (header && starts_with(s, "Begin Triggerblock ")) {
    std::int64_t base = 0;
    if (parse_asc_date(s.substr(19), &base)) base_us_ = base;
    return false;
  }
  if (header && starts_with(s, "date ")) {
    std::int64_t base = 0;
    if (!have_frames_ && parse_asc_date(s.substr(5), &base)) base_us_ = base;
    return false;
  }
  if (header && starts_with(s, "base ")) {
    const std::vector<std::string_view> w = split_ws(s);  // header line: once per file
    for (std::size_t i = 0; i + 1 < w.size(); ++i) {
      if (is(w[i], "base")) base_ = is(w[i + 1], "dec") ? 10 : 16;
      if (is(w[i], "timestamps")) relative_ = is(w[i + 1], "relative");
    }
    return false;
  }
  if (c0 >= '0' && c0 <= '9' && classic_frame(s, out)) return true;
  Words w(s);
  std::int64_t t_us = 0;
  if (!w.has(3) || !parse_seconds_us(w[0], &t_us)) {
    // A frame line but for its time ("abc", "nan", "-5.0", "1e999") is an error, not a header.
    if (frame_shape(w)) fail(fmt::format("expected a time in seconds, got '{}'", w[0]));
    return false;  // header/statistics lines
  }
  t_us = absolute_us(t_us);
  if (is(w[1], "CANFD")) {
    *out = LogFrameView{};
    out->timed.timestamp_us = t_us;
    fd_frame(w, out);
    return true;
  }
  std::uint64_t channel = 0;
  if (!parse_u64(w[1], 10, &channel)) {
    // "<t> 1x 123 Rx d ..." (or -1, or a channel past 2^64) starts like a frame: an error, not
    // a frame dropped without a word.
    if (w.has(5) && looks_like_id(w[2]) && (is(w[3], "Rx") || is(w[3], "Tx")) &&
        (is(w[4], "d") || is(w[4], "r"))) {
      fail(fmt::format("expected a channel number, got '{}'", w[1]));
    }
    return false;  // other events ("Start of measurement", ...)
  }
  if (is(w[2], "ErrorFrame")) {
    ++skipped_count_;
    return false;
  }
  if (!w.has(5) || (!is(w[3], "Rx") && !is(w[3], "Tx"))) {
    // "<t> <ch> <id> Qx d ..." starts like a frame: an error, not a line to pass over.
    // TxRq (a transmit request, which real logs hold) is an event, not a frame: passed over.
    if (w.has(5) && !is(w[3], "TxRq") && looks_like_id(w[2]) && (is(w[4], "d") || is(w[4], "r"))) {
      fail(fmt::format("expected Rx or Tx after the ID, got '{}'", w[3]));
    }
    return false;  // statistics, J1939, ...
  }
  *out = LogFrameView{};
  out->timed.timestamp_us = t_us;
  out->interface_name = interface_for_channel(channel);
  out->direction = is(w[3], "Rx") ? Direction::rx : Direction::tx;
  hal::CanFrame& fr = out->timed.frame;
  parse_id(w[2], &fr);
  if (is(w[4], "r")) {
    fr.remote = true;
    std::uint64_t dlc = 0;
    if (w.has(6) && parse_u64(w[5], base_, &dlc) && dlc <= 8) {
      fr.len = static_cast<std::uint8_t>(dlc);
    }
  } else if (is(w[4], "d")) {
    std::uint64_t dlc = 0;
    if (!w.has(6) || !parse_u64(w[5], 16, &dlc) || dlc > 15) fail("expected a DLC");
    const std::size_t len = std::min<std::size_t>(dlc, 8);
    if (!w.has(6 + len)) fail(fmt::format("DLC {} but {} data bytes", dlc, w.count() - 6));
    fr.len = static_cast<std::uint8_t>(len);
    for (std::size_t i = 0; i < len; ++i) fr.data[i] = parse_byte(w[6 + i]);
    if (dlc > 8) out->len8_dlc = static_cast<std::uint8_t>(dlc);
  } else {
    fail(fmt::format("expected 'd' or 'r' after the direction, got '{}'", w[4]));
  }
  have_frames_ = true;
  return true;
}

std::int64_t AscScanner::absolute_us(std::int64_t t_us) {
  // Two's-complement sums (the times are at most 1e18 each; a log of absurd relative times
  // wraps instead of overflowing a signed integer).
  if (relative_) {
    last_us_ = static_cast<std::int64_t>(static_cast<std::uint64_t>(last_us_) +
                                         static_cast<std::uint64_t>(t_us));
    t_us = last_us_;
  }
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(t_us) +
                                   static_cast<std::uint64_t>(base_us_));
}

// The line every logger writes most, "<s>.<frac> <channel> <hex id>[x] Rx|Tx d <dlc 0..8>
// <dlc two-digit hex bytes> [anything]", read in one pass without splitting the line into words
// (the split costs more than the rest of the pipeline's parsing). Anything else -- another base,
// a remote or CAN FD frame, a DLC above 8, an odd token, an ID out of range -- returns false
// without touching the scanner's state, and the general path below reads the line (and names
// its error). tests/canlog/asc_agreement_test.cpp holds both paths to the reference reader.
bool AscScanner::classic_frame(std::string_view s, LogFrameView* out) {
  if (base_ != 16) return false;
  const char* p = s.data();
  const char* const e = p + s.size();
  const auto sep = [&e](const char* q) { return q < e && (*q == ' ' || *q == '\t'); };
  // One or more separators, else nullptr; 8 bytes at a time (the ID column is space-padded)
  // while they lie inside the text: bytes past the line's end are its trimmed blanks and the LF,
  // and the result is clamped to the line.
  const char* const limit = text_.data() + text_.size();
  const auto skip = [&](const char* q) -> const char* {
    if (!sep(q)) return nullptr;
    ++q;
    if (!sep(q)) return q;  // the usual single blank (between data bytes)
    for (; q + 8 <= limit; q += 8) {
      const std::uint64_t non_separators = ~Words::separators8(q) & 0xFFU;
      if (non_separators != 0) {
        q += __builtin_ctzll(non_separators);
        return q < e ? q : e;
      }
    }
    while (sep(q)) ++q;
    return q < e ? q : e;
  };
  const auto dec = [](char c) { return static_cast<unsigned>(c) - '0' < 10U; };
  // Time: 1..13 whole digits (parse_seconds_us allows up to 1e12), '.', 1..9 fraction digits.
  std::uint64_t whole = 0;
  const char* start = p;
  while (p < e && dec(*p)) whole = whole * 10U + static_cast<std::uint64_t>(*p++ - '0');
  if (p - start > 13 || whole > 1000000000000ULL || p == e || *p != '.') return false;
  ++p;
  start = p;
  std::uint64_t frac_us = 0;
  if (e - p > 6 && dec(p[0]) && dec(p[1]) && dec(p[2]) && dec(p[3]) && dec(p[4]) && dec(p[5]) &&
      !dec(p[6])) {  // the usual six digits, unrolled
    for (int k = 0; k < 6; ++k) frac_us = frac_us * 10U + static_cast<std::uint64_t>(p[k] - '0');
    p += 6;
  }
  while (p < e && dec(*p)) {
    if (p - start < 6) frac_us = frac_us * 10U + static_cast<std::uint64_t>(*p - '0');
    ++p;
  }
  const std::ptrdiff_t frac_digits = p - start;
  if (frac_digits == 0 || frac_digits > 9) return false;
  for (std::ptrdiff_t k = frac_digits; k < 6; ++k) frac_us *= 10U;
  // Channel: decimal.
  if ((p = skip(p)) == nullptr) return false;
  std::uint64_t channel = 0;
  start = p;
  while (p < e && dec(*p)) channel = channel * 10U + static_cast<std::uint64_t>(*p++ - '0');
  if (p == start || p - start > 9) return false;
  // ID: 1..8 hex digits, 'x' or 'X' for an extended one.
  if ((p = skip(p)) == nullptr) return false;
  std::uint64_t id = 0;
  start = p;
  for (int d = 0; p < e && (d = digit(*p)) >= 0; ++p) id = (id << 4U) | static_cast<unsigned>(d);
  if (p == start || p - start > 8) return false;
  const bool extended = p < e && (*p == 'x' || *p == 'X');
  if (extended) ++p;
  if (id > (extended ? hal::kCanExtendedIdMask : 0x7FFU)) return false;
  // Direction, 'd', DLC.
  if ((p = skip(p)) == nullptr || e - p < 2 || (p[0] != 'R' && p[0] != 'T') || p[1] != 'x') {
    return false;
  }
  const bool rx = p[0] == 'R';
  if ((p = skip(p + 2)) == nullptr || p == e || *p != 'd') return false;
  if ((p = skip(p + 1)) == nullptr || p == e || !dec(*p) || *p > '8') return false;
  const auto len = static_cast<std::size_t>(*p++ - '0');
  if (p < e && !sep(p)) return false;
  std::uint8_t bytes[8] = {};
  for (std::size_t i = 0; i < len; ++i) {
    if (e - p >= 3 && p[0] == ' ' &&
        (e - p == 3 || p[3] == ' ')) {  // " XX" then a blank or the end
      const int hi = digit(p[1]);
      const int lo = digit(p[2]);
      if (hi < 0 || lo < 0) return false;
      bytes[i] = static_cast<std::uint8_t>((hi << 4) | lo);
      p += 3;
      continue;
    }
    if ((p = skip(p)) == nullptr || e - p < 2) return false;
    const int hi = digit(p[0]);
    const int lo = digit(p[1]);
    p += 2;
    if (hi < 0 || lo < 0 || (p < e && !sep(p))) return false;
    bytes[i] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  // Accepted: the rest of the line (Length, BitCount, ...) is not read, as on the general path.
  // Every field set one by one: `*out = LogFrameView{}` costs as much as the parsing above.
  // The guard is written from the members, not as a number, so that it holds on 32-bit hosts
  // too: the frame, the name's view, and len8_dlc + direction padded to the frame's alignment.
  static_assert(sizeof(LogFrameView) == sizeof(hal::TimedCanFrame) + sizeof(std::string_view) +
                                            alignof(hal::TimedCanFrame),
                "a field was added to LogFrameView: set it below");
  out->timed.timestamp_us = absolute_us(static_cast<std::int64_t>(whole * 1000000ULL + frac_us));
  hal::CanFrame& fr = out->timed.frame;
  fr.id = static_cast<std::uint32_t>(id);
  fr.len = static_cast<std::uint8_t>(len);
  fr.extended = extended;
  fr.remote = false;
  fr.fd = false;
  fr.error = false;
  fr.fd_flags = 0;
  std::memcpy(fr.data, bytes, sizeof bytes);
  std::memset(fr.data + sizeof bytes, 0, sizeof fr.data - sizeof bytes);
  out->interface_name = interface_for_channel(channel);
  out->len8_dlc = 0;
  out->direction = rx ? Direction::rx : Direction::tx;
  have_frames_ = true;
  return true;
}

void AscScanner::fd_frame(const Words& w, LogFrameView* out) {
  // t CANFD ch dir id [name] brs esi dlc len bytes...
  std::uint64_t channel = 0;
  if (!w.has(9) || !parse_u64(w[2], 10, &channel) || (!is(w[3], "Rx") && !is(w[3], "Tx"))) {
    fail("expected 'CANFD <channel> <Rx|Tx> <id> ...'");
  }
  out->interface_name = interface_for_channel(channel);
  out->direction = is(w[3], "Rx") ? Direction::rx : Direction::tx;
  hal::CanFrame& fr = out->timed.frame;
  parse_id(w[4], &fr);
  std::size_t i = 5;
  if (!is(w[i], "0") && !is(w[i], "1")) ++i;  // symbolic name
  std::uint64_t brs = 0;
  std::uint64_t esi = 0;
  std::uint64_t dlc = 0;
  std::uint64_t len = 0;
  if (!w.has(i + 4) || !parse_u64(w[i], 10, &brs) || !parse_u64(w[i + 1], 10, &esi) ||
      !parse_u64(w[i + 2], 16, &dlc) || !parse_u64(w[i + 3], 10, &len) || brs > 1 || esi > 1 ||
      dlc > 15 || len > 64) {
    fail("expected '<brs> <esi> <dlc> <data length>' in a CANFD line");
  }
  i += 4;
  if (!w.has(i + len)) fail(fmt::format("data length {} but fewer bytes", len));
  fr.fd = true;
  fr.len = static_cast<std::uint8_t>(len);
  fr.fd_flags = static_cast<std::uint8_t>((brs != 0 ? hal::kCanFdFlagBrs : 0U) |
                                          (esi != 0 ? hal::kCanFdFlagEsi : 0U));
  for (std::size_t k = 0; k < len; ++k) fr.data[k] = parse_byte(w[i + k]);
}

void AscScanner::parse_id(std::string_view s, hal::CanFrame* frame) const {
  bool extended = false;
  if (!s.empty() && (s.back() == 'x' || s.back() == 'X')) {
    extended = true;
    s.remove_suffix(1);
  }
  std::uint64_t id = 0;
  if (!parse_u64(s, base_, &id) || id > (extended ? hal::kCanExtendedIdMask : 0x7FFU)) {
    fail(fmt::format("bad CAN ID '{}'", s));
  }
  frame->id = static_cast<std::uint32_t>(id);
  frame->extended = extended;
}

bool AscScanner::looks_like_id(std::string_view s) const {
  if (!s.empty() && (s.back() == 'x' || s.back() == 'X')) s.remove_suffix(1);
  std::uint64_t id = 0;
  return parse_u64(s, base_, &id);
}

bool AscScanner::frame_shape(const Words& w) const {
  std::uint64_t channel = 0;
  if (!w.has(5)) return false;
  const bool direction = is(w[3], "Rx") || is(w[3], "Tx");
  if (is(w[1], "CANFD")) return parse_u64(w[2], 10, &channel) && direction;
  return parse_u64(w[1], 10, &channel) && looks_like_id(w[2]) && direction &&
         (is(w[4], "d") || is(w[4], "r"));
}

std::uint8_t AscScanner::parse_byte(std::string_view s) const {
  if (s.size() == 2 && base_ == 16) {  // the common case: two hex digits
    const int hi = digit(s[0]);
    const int lo = digit(s[1]);
    if (hi >= 0 && lo >= 0) return static_cast<std::uint8_t>((hi << 4) | lo);
  }
  std::uint64_t v = 0;
  if (!parse_u64(s, base_, &v) || v > 255) fail(fmt::format("bad data byte '{}'", s));
  return static_cast<std::uint8_t>(v);
}

LogFormat detect_log_format(std::string_view head) {
  if (starts_with(head, "LOGG")) return LogFormat::kBlf;
  if (starts_with(head, "\xEF\xBB\xBF")) head.remove_prefix(3);
  std::size_t pos = 0;
  while (pos < head.size()) {
    std::size_t end = head.find('\n', pos);
    if (end == std::string_view::npos) end = head.size();
    const std::string_view line = trim(head.substr(pos, end - pos));
    pos = end + 1;
    if (line.empty() || starts_with(line, "#")) continue;
    if (starts_with(line, "(")) return LogFormat::kCandump;
    if (starts_with(line, "date ") || starts_with(line, "base ") || starts_with(line, "//") ||
        starts_with(line, "Begin Triggerblock") || starts_with(line, "internal events")) {
      return LogFormat::kAsc;
    }
    const std::vector<std::string_view> w = split_ws(line);
    std::int64_t t = 0;
    if (w.size() >= 3 && parse_seconds_us(w[0], &t)) return LogFormat::kAsc;
    return LogFormat::kUnknown;
  }
  return LogFormat::kUnknown;
}

const char* log_format_name(LogFormat format) {
  switch (format) {
    case LogFormat::kCandump:
      return "candump";
    case LogFormat::kAsc:
      return "asc";
    case LogFormat::kBlf:
      return "blf";
    case LogFormat::kUnknown:
      break;
  }
  return "unknown";
}

ReadResult read_asc(std::string_view text, const std::string& file_name) {
  AscScanner scanner(text, file_name);
  ReadResult result;
  // At most one frame per line: the lines of the first 64 KiB scaled to the whole text (one
  // allocation for a log of even line lengths, without a pass over all of it), and never more
  // than a frame per 11 bytes (the shortest frame line with its LF is "0 1 0 Rx r\n").
  const std::size_t sample = std::min<std::size_t>(text.size(), 64U << 10U);
  const auto sample_lines =
      static_cast<std::size_t>(std::count(text.begin(), text.begin() + sample, '\n')) + 1;
  const std::uint64_t estimate =
      sample == 0 ? 0 : static_cast<std::uint64_t>(sample_lines) * text.size() / sample + 16;
  result.frames.reserve(
      static_cast<std::size_t>(std::min<std::uint64_t>(estimate, text.size() / 11 + 1)));
  LogFrameView view;
  while (scanner.next(&view)) {
    LogFrame& f = result.frames.emplace_back();
    f.timed = view.timed;
    f.interface_name.assign(view.interface_name.data(), view.interface_name.size());
    f.len8_dlc = view.len8_dlc;
    f.direction = view.direction;
  }
  result.skipped_count = scanner.skipped_count();
  return result;
}

ReadResult read_blf(std::string_view bytes, const std::string& file_name) {
  return BlfReader(bytes, file_name).run();
}

ReadResult read_log(const std::string& path, LogFormat* format_out) {
  const std::string bytes = read_text_file(path);
  const LogFormat format = detect_log_format(std::string_view(bytes).substr(0, 4096));
  if (format_out != nullptr) *format_out = format;
  switch (format) {
    case LogFormat::kBlf:
      return read_blf(bytes, path);
    case LogFormat::kAsc:
      return read_asc(bytes, path);
    case LogFormat::kCandump:
      return read_candump(std::string_view(bytes), path);
    case LogFormat::kUnknown:
      break;
  }
  // Not recognisably ASC or BLF: read as candump, whose error names the first bad line:column.
  return read_candump(std::string_view(bytes), path);
}
void write_asc(std::ostream& out, const std::vector<LogFrame>& frames) {
  // Measurement start is the earliest frame, not the first: a log whose clock stepped back
  // (candump's times are the host's) gave negative times written as "0.-04000".
  std::int64_t t0 = frames.empty() ? 0 : frames.front().timed.timestamp_us;
  for (const LogFrame& f : frames) t0 = std::min(t0, f.timed.timestamp_us);
  const std::string date = asc_date(t0);
  out << "date " << date << "\nbase hex  timestamps absolute\ninternal events logged\n"
      << "// version 9.0.0\nBegin Triggerblock " << date << "\n   0.000000 Start of measurement\n";
  for (const LogFrame& f : frames) {
    const hal::CanFrame& fr = f.timed.frame;
    const std::int64_t dt = f.timed.timestamp_us - t0;
    const std::string t = fmt::format("{}.{:06d}", dt / 1000000, static_cast<int>(dt % 1000000));
    if (fr.error) {
      // ASC's own error event, as python-can's ASCWriter writes it (the class bits in the ID
      // and the data have no place there); read back as an error frame, not as data.
      out << fmt::format("{:>11} {}  ErrorFrame\n", t, channel_for_interface(f.interface_name));
      continue;
    }
    const std::string id = fr.extended ? fmt::format("{:X}x", fr.id) : fmt::format("{:X}", fr.id);
    const char* dir = f.direction == Direction::tx ? "Tx" : "Rx";
    const std::uint64_t ch = channel_for_interface(f.interface_name);
    std::string bytes;
    for (std::size_t i = 0; i < fr.len; ++i) bytes += fmt::format(" {:02X}", fr.data[i]);
    if (fr.fd) {
      out << fmt::format(
          "{:>11} CANFD {:>3} {:<4} {:>8}  {:>32} {} {} {:x} {:>2}{} {:>8} {:>4} "
          "{:>8X} {:>8} {:>8} {:>8} {:>8} {:>8}\n",
          t, ch, dir, id, "", (fr.fd_flags & hal::kCanFdFlagBrs) != 0 ? 1 : 0,
          (fr.fd_flags & hal::kCanFdFlagEsi) != 0 ? 1 : 0, len_to_fd_dlc(fr.len), fr.len, bytes, 0,
          0, 0x1000, 0, 0, 0, 0, 0);
    } else if (fr.remote) {
      out << fmt::format("{:>11} {}  {:<15} {:<4} r {:x}\n", t, ch, id, dir, fr.len);
    } else {
      const unsigned dlc = f.len8_dlc != 0 ? f.len8_dlc : fr.len;
      out << fmt::format("{:>11} {}  {:<15} {:<4} d {:x}{}\n", t, ch, id, dir, dlc, bytes);
    }
  }
  out << "End TriggerBlock\n";
}

void write_asc_file(const std::string& path, const std::vector<LogFrame>& frames) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(fmt::format("{}: cannot open for writing", path));
  write_asc(out, frames);
  out.flush();
  if (!out) throw std::runtime_error(fmt::format("{}: write error", path));
}

}  // namespace sideslip::canlog
