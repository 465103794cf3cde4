// The zero-copy AscScanner (behind read_asc and read_log) against the reader it replaced, kept
// as tests/canlog/reference_asc.hpp: the same frames (every field, all 64 data bytes), the same
// ErrorFrame count for every text the old reader accepted, the same LogParseError (message
// "<file>:<line>: <what>", line) for every text it rejected. Texts come from the grammar's
// corners, every truncation and one-byte substitution of them, random token soups, and a long
// written log in hex, decimal and relative-time flavours.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "canlog/vector_log.hpp"
#include "reference_asc.hpp"

namespace {

namespace canlog = sideslip::canlog;

struct Outcome {
  bool failed{false};
  std::string error;
  std::size_t line{0};
  canlog::ReadResult result;
};

template <typename Read>
Outcome run(Read read, const std::string& text) {
  Outcome o;
  try {
    o.result = read(text, "t.asc");
  } catch (const canlog::LogParseError& e) {
    o.failed = true;
    o.error = e.what();
    o.line = e.line();
  }
  return o;
}

// "" when equal, else what differs (for the failure message).
std::string compare(const Outcome& a, const Outcome& b) {
  if (a.failed != b.failed || a.error != b.error || a.line != b.line) {
    return "outcome: reference '" + a.error + "' new '" + b.error + "'";
  }
  if (a.result.skipped_count != b.result.skipped_count) return "skipped_count";
  if (a.result.frames.size() != b.result.frames.size()) {
    return "frame count " + std::to_string(a.result.frames.size()) + " vs " +
           std::to_string(b.result.frames.size());
  }
  for (std::size_t i = 0; i < a.result.frames.size(); ++i) {
    const canlog::LogFrame& x = a.result.frames[i];
    const canlog::LogFrame& y = b.result.frames[i];
    const auto& fx = x.timed.frame;
    const auto& fy = y.timed.frame;
    if (x.timed.timestamp_us != y.timed.timestamp_us || x.interface_name != y.interface_name ||
        x.len8_dlc != y.len8_dlc || x.direction != y.direction || fx.id != fy.id ||
        fx.len != fy.len || fx.extended != fy.extended || fx.remote != fy.remote ||
        fx.fd != fy.fd || fx.error != fy.error || fx.fd_flags != fy.fd_flags ||
        std::memcmp(fx.data, fy.data, sizeof fx.data) != 0) {
      return "frame " + std::to_string(i);
    }
  }
  return "";
}

void expect_same(const std::string& text) {
  const Outcome ref = run(canlog::reference_asc::read_asc, text);
  const Outcome now = run(canlog::read_asc, text);
  const std::string diff = compare(ref, now);
  EXPECT_EQ(diff, "") << "text:\n" << text;
}

const char* const kHeader =
    "date Wed Dec 16 04:45:17.833 PM 2026\n"
    "base hex  timestamps absolute\n"
    "internal events logged\n"
    "// version 9.0.0\n"
    "Begin Triggerblock Tue Nov 14 10:13:20.0 PM 2023\n"
    "   0.000000 Start of measurement\n";

// One line per corner of the grammar (valid and not).
const std::vector<std::string>& corner_lines() {
  static const std::vector<std::string> kLines = {
      "   0.010000 1  131             Rx   d 1 00",
      " 0.020000 1  132x            Tx   d 8 00 01 02 03 04 05 06 07",
      "0.030000 2 7FF Rx d 2 aB Cd  Length = 123 BitCount = 64",
      "0.04 3 1FFFFFFFx Rx d 0",
      "0.05 1 800 Rx d 1 00",
      "0.06 1 20000000x Rx d 1 00",
      "0.07 1 12 Rx d F 00 01 02 03 04 05 06 07",
      "0.08 1 12 Rx d 9 00 01 02 03 04 05 06",
      "0.09 1 12 Rx d 10 00",
      "0.10 1 12 Rx d",
      "0.11 1 12 Rx d x",
      "0.12 1 12 Rx d 2 00 100",
      "0.13 1 12 Rx d 2 00 G0",
      "0.14 1 12 Rx r",
      "0.15 1 12 Tx r 8",
      "0.16 1 12 Rx r 9",
      "0.17 1 12 Rx r zz",
      "0.18 1 12 Rx q 1",
      "0.19 1 ErrorFrame",
      "0.20 1 ErrorFrame ECC: 10100010",
      "0.21 CANFD   1 Rx       3E0x                                   1 0 b 20 00 01 02 03 04 "
      "05 06 07 08 09 0A 0B 0C 0D 0E 0F 10 11 12 13        0    0     3000        0        0",
      "0.22 CANFD 2 Tx 123 MsgName 0 1 8 8 00 01 02 03 04 05 06 07",
      "0.23 CANFD 2 Tx 123 0 1 8 8 00 01 02 03 04 05 06",
      "0.24 CANFD 2 Tx 123 2 1 8 8 00 01 02 03 04 05 06 07",
      "0.25 CANFD 2 Xx 123 0 1 8 8 00 01 02 03 04 05 06 07",
      "0.26 CANFD 2 Rx",
      "0.27 CANFD x Rx 1 0 0 0 0 0",
      "0.28 CANFD 1 Rx 1 0 0 0 65 0",
      "0.29 CANFD 1 Rx 1 0 0 10 0 0",
      "0.30 CANFD 1 Rx 1 0 0 F 64 " +
          [] {
            std::string s;
            for (int i = 0; i < 64; ++i) s += "AA ";
            return s;
          }(),
      "0.31 0 100 Rx d 1 01",
      "0.32 18446744073709551616 100 Rx d 1 01",
      "0.33 18446744073709551615 100 Rx d 1 01",
      "0.34 1 Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%",
      "0.35 1 100 Rx",
      "0.36 1 100 Rx d",
      "0.37 1 100 Rx d 1 0001",
      "0.38 1 100 Rx d 1 ff",
      "0.39 1 100 Rx d 1 +1",
      "0.40 1 -100 Rx d 1 01",
      "0.41 1 x Rx d 1 01",
      "0.42 1 X Rx d 1 01",
      "0.43 1 00000000000000000000123 Rx d 1 01",
      "0.44 1 10000000000000000 Rx d 1 01",
      "0.4500000009 1 100 Rx d 1 01",
      "0.4500000 1 100 Rx d 1 01",
      "0. 1 100 Rx d 1 01",
      ".5 1 100 Rx d 1 01",
      "1.2.3 1 100 Rx d 1 01",
      "1000000000000.999999 1 100 Rx d 1 01",
      "1000000000001 1 100 Rx d 1 01",
      "7 1 100 Rx d 1 01",
      "\t0.5\t1\t100\tRx\td\t1\t01\t",
      "0.5 1 100 Rx d 1 01\r",
      "0.5 1 100 Rx d 1 01 \r \t",
      "\r0.5 1 100 Rx d 1 01",
      "0.5 1 100\rRx d 1 01",
      "0.6 1 100 Rx d 2 01\r02",
      // The one-pass path for classic frames: runs of blanks longer than its 8-byte steps, blanks
      // past the line's end (trimmed), a DLC with its bytes missing behind trailing blanks.
      "0.61 1 100                    Rx   d 2 01 02",
      "0.62 1 100 Rx d 0                   ",
      "0.63 1 100 Rx d 2 01\t \t 02",
      "0.64 1 1A0 Rx d 1                   ",
      "0.65 1 1A0 Rx d 2 01                   ",
      "0.66 1 1A0x Rx d 8 01 02 03 04 05 06 07 08 09",
      // A frame line but for its time or its direction: an error, not a line passed over.
      "abc 1 100 Rx d 1 01",
      "nan 1 100 Rx d 1 01",
      "-5.0 1 100 Rx d 1 01",
      "1e999 1 100 Rx d 1 01",
      "abc CANFD 1 Rx 1 0 0 0 0 0",
      "0.67 1 100 Qx d 1 01",
      "0.68 1 100x Qx r",
      "0.69 1 Foo Qx d 1 01",
      "0.70 1 100 TxRq d 1 01",
      "abc 1 Foo Rx d 1 01",
      "0.71 1x 100 Rx d 1 01",
      "0.72 -1 100 Tx r",
      "0.73 99999999999999999999 100 Rx d 1 01",
      "0.74 Start 100 Rx d 1 01",
      "0.75 Start of measurement",
      "Begin Triggerblock Mon Jan 01 11:59:59 am 2024",
      "Begin Triggerblock Mon Jan 01 12:00:00.5 pm 2024",
      "Begin Triggerblock garbage",
      "Begin TriggerBlock Mon Jan 01 12:00:00 2024",
      "date Sat Feb 29 23:59:59.999 2020",
      "date Sat Feb 29 23:59:59.999",
      "base dec timestamps relative",
      "base hex timestamps absolute",
      "base dec",
      "timestamps relative base",
      "End TriggerBlock",
      "// comment 0.1 1 100 Rx d 1 01",
      "0.7 1 256 Rx d 2 255 16",
      "0.7 1 2048 Rx d 2 256 16",
      "0.8 CANFD 1 Rx 100 1 0 2 2 10 255",
      "",
      "   ",
      "0.9 1 100 Rx d 1 01 " + std::string(200, 'z'),
      [] {
        std::string s = "0.95 CANFD 1 Rx 1 0 0 F 64";
        for (int i = 0; i < 100; ++i) s += " 0" + std::to_string(i % 10);
        return s;
      }(),
  };
  return kLines;
}

TEST(AscAgreement, EveryCornerLineAfterEachHeaderFlavour) {
  const std::vector<std::string> headers = {
      "", kHeader, "base dec  timestamps absolute\n", "base hex  timestamps relative\n",
      "base dec timestamps relative\nBegin Triggerblock Tue Nov 14 10:13:20.0 PM 2023\n"};
  for (const std::string& h : headers) {
    for (const std::string& line : corner_lines()) {
      for (const char* term : {"\n", "\r\n", ""}) {
        expect_same(h + line + term);
        expect_same(h + "0.001 1 100 Rx d 1 01\n" + line + term + "0.002 1 101 Rx d 1 02\n");
      }
    }
  }
}

TEST(AscAgreement, AllCornerLinesInOneFile) {
  // Only the lines both readers accept, so the whole file is read (the failing ones end it).
  std::string all = kHeader;
  for (const std::string& line : corner_lines()) {
    if (!run(canlog::reference_asc::read_asc, line + "\n").failed) all += line + "\n";
  }
  expect_same(all);
  expect_same("base dec timestamps relative\n" + all);
}

TEST(AscAgreement, EveryTruncationAndOneByteSubstitution) {
  const char kSubst[] = {' ', '\t', '\r', '\n', '0', '1', '9', 'A', 'f',  'x',    'X',   '.',
                         'd', 'r',  'R',  'T',  'g', '/', '-', '+', '\0', '\x7f', '\xff'};
  for (const std::string& line : corner_lines()) {
    const std::string text = std::string("0.001 1 100 Rx d 1 01\n") + line + "\n";
    for (std::size_t n = 0; n <= text.size(); ++n) expect_same(text.substr(0, n));
    for (std::size_t i = 0; i < text.size(); ++i) {
      for (const char c : kSubst) {
        std::string t = text;
        t[i] = c;
        expect_same(t);
      }
    }
  }
}

TEST(AscAgreement, RandomTokenSoup) {
  const std::vector<std::string> tokens = {"0.5",
                                           "1.000001",
                                           "12",
                                           "1",
                                           "2",
                                           "0",
                                           "CANFD",
                                           "Rx",
                                           "Tx",
                                           "d",
                                           "r",
                                           "8",
                                           "F",
                                           "40",
                                           "64",
                                           "00",
                                           "ff",
                                           "1FFx",
                                           "7FF",
                                           "800",
                                           "x",
                                           "ErrorFrame",
                                           "//",
                                           "base",
                                           "dec",
                                           "hex",
                                           "timestamps",
                                           "relative",
                                           "date",
                                           "Begin",
                                           "Triggerblock",
                                           "Mon Jan 01 10:00:00 2024",
                                           "Name",
                                           "Length",
                                           "=",
                                           " ",
                                           "\t",
                                           "\n",
                                           "\r\n",
                                           "\n",
                                           "\n",
                                           "1.5",
                                           "3E0x",
                                           "0.0"};
  std::mt19937 rng(20240613U);
  std::uniform_int_distribution<std::size_t> pick(0, tokens.size() - 1);
  std::uniform_int_distribution<int> count(1, 60);
  for (int iter = 0; iter < 20000; ++iter) {
    std::string text;
    const int n = count(rng);
    for (int k = 0; k < n; ++k) {
      text += tokens[pick(rng)];
      if (rng() % 3U != 0U) text += ' ';
    }
    expect_same(text);
    if (::testing::Test::HasFailure()) return;
  }
}

// A long log as write_asc writes it (classic, remote, len8_dlc, FD, several channels), and
// the same in decimal and with relative times, frame for frame.
TEST(AscAgreement, LongWrittenLog) {
  std::mt19937 rng(7U);
  std::vector<canlog::LogFrame> frames;
  std::int64_t t = 1700000000000000;
  for (int i = 0; i < 5000; ++i) {
    canlog::LogFrame f;
    t += static_cast<std::int64_t>(rng() % 20000U);
    f.timed.timestamp_us = t;
    f.interface_name = "can" + std::to_string(rng() % 12U);
    f.direction = rng() % 2U != 0U ? canlog::Direction::rx : canlog::Direction::tx;
    auto& fr = f.timed.frame;
    fr.extended = rng() % 3U == 0U;
    fr.id = static_cast<std::uint32_t>(rng()) & (fr.extended ? 0x1FFFFFFFU : 0x7FFU);
    const unsigned kind = static_cast<unsigned>(rng() % 10U);
    if (kind == 0U) {
      fr.remote = true;
      fr.len = static_cast<std::uint8_t>(rng() % 9U);
    } else if (kind == 1U) {
      fr.fd = true;
      static const std::uint8_t kLens[] = {0, 3, 8, 12, 16, 20, 24, 32, 48, 64};
      fr.len = kLens[rng() % 10U];
      fr.fd_flags = static_cast<std::uint8_t>(rng() % 4U);
    } else {
      fr.len = static_cast<std::uint8_t>(rng() % 9U);
      if (fr.len == 8 && rng() % 4U == 0U) f.len8_dlc = static_cast<std::uint8_t>(9 + rng() % 7U);
    }
    if (!fr.remote) {
      for (std::size_t k = 0; k < fr.len; ++k) fr.data[k] = static_cast<std::uint8_t>(rng());
    }
    frames.push_back(f);
  }
  std::ostringstream os;
  canlog::write_asc(os, frames);
  const std::string text = os.str();
  expect_same(text);
  const Outcome now = run(canlog::read_asc, text);
  ASSERT_FALSE(now.failed) << now.error;
  EXPECT_EQ(now.result.frames.size(), frames.size());
  // Relative times: each frame line's time becomes the sum so far.
  std::string relative = text;
  const std::size_t p = relative.find("timestamps absolute");
  ASSERT_NE(p, std::string::npos);
  relative.replace(p, 19, "timestamps relative");
  expect_same(relative);
  // Decimal: the same digits read in base 10 (many ids and bytes now fail or differ).
  std::string dec = text;
  const std::size_t q = dec.find("base hex");
  ASSERT_NE(q, std::string::npos);
  dec.replace(q, 8, "base dec");
  expect_same(dec);
}

// Times that step back (a candump log's host clock) are written from the earliest frame, so no
// line has a negative time (it was "0.-04000"), and read back as they were.
TEST(AscWriter, TimesThatStepBackAreWrittenFromTheEarliestFrame) {
  std::vector<canlog::LogFrame> frames(3);
  const std::int64_t times_us[] = {5'000'000, 4'960'000, 5'010'000};
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].interface_name = "can0";
    frames[i].timed.timestamp_us = times_us[i];
    frames[i].timed.frame.id = 0x100U + static_cast<std::uint32_t>(i);
    frames[i].timed.frame.len = 1;
  }
  std::ostringstream os;
  canlog::write_asc(os, frames);
  const std::string text = os.str();
  EXPECT_EQ(text.find(".-"), std::string::npos) << text;
  EXPECT_NE(text.find("   0.040000 1  100"), std::string::npos) << text;
  EXPECT_NE(text.find("   0.000000 1  101"), std::string::npos) << text;
  EXPECT_NE(text.find("   0.050000 1  102"), std::string::npos) << text;
  const Outcome back = run(canlog::read_asc, text);
  ASSERT_FALSE(back.failed) << back.error;
  ASSERT_EQ(back.result.frames.size(), 3U);
  EXPECT_EQ(back.result.frames[0].timed.timestamp_us - back.result.frames[1].timed.timestamp_us,
            40'000);
  EXPECT_EQ(back.result.frames[2].timed.timestamp_us - back.result.frames[1].timed.timestamp_us,
            50'000);
}

// The scanner by itself: the same frames as read_asc, the interface names shared per channel,
// the ErrorFrame count and the line number of the last line.
TEST(AscScanner, StreamsWhatReadAscReturns) {
  const std::string text = std::string(kHeader) +
                           "0.1 1 100 Rx d 1 01\n0.2 2 ErrorFrame\n0.3 2 101 Tx d 0\n"
                           "0.4 1 102 Rx r 2\n0.5 CANFD 3 Rx 5 0 1 2 2 AA BB\nEnd TriggerBlock";
  const canlog::ReadResult r = canlog::read_asc(text, "t.asc");
  canlog::AscScanner scanner(text, "t.asc");
  canlog::LogFrameView v;
  std::size_t n = 0;
  std::string_view can0;
  while (scanner.next(&v)) {
    ASSERT_LT(n, r.frames.size());
    EXPECT_EQ(v.interface_name, r.frames[n].interface_name);
    EXPECT_EQ(v.timed.timestamp_us, r.frames[n].timed.timestamp_us);
    EXPECT_TRUE(canlog::same_frame(v.timed.frame, r.frames[n].timed.frame));
    if (v.interface_name == "can0") {
      if (can0.empty()) can0 = v.interface_name;
      EXPECT_EQ(v.interface_name.data(), can0.data());  // interned, not made per frame
    }
    ++n;
  }
  EXPECT_EQ(n, 4U);
  EXPECT_EQ(scanner.skipped_count(), 1U);
  EXPECT_EQ(r.skipped_count, 1U);
  EXPECT_EQ(scanner.line_number(), 12U);
  EXPECT_EQ(r.frames[3].interface_name, "can2");
}

TEST(AscScanner, BadLineNamesFileAndLine) {
  const std::string text = std::string(kHeader) + "0.1 1 100 Rx d 1 01\n0.2 1 100 Rx d 3 01\n";
  canlog::AscScanner scanner(text, "lap.asc");
  canlog::LogFrameView v;
  ASSERT_TRUE(scanner.next(&v));
  try {
    scanner.next(&v);
    FAIL() << "no error";
  } catch (const canlog::LogParseError& e) {
    EXPECT_STREQ(e.what(), "lap.asc:8: DLC 3 but 1 data bytes");
    EXPECT_EQ(e.line(), 8U);
  }
}

TEST(AscScanner, FrameLineWithBadTimeChannelOrDirectionIsAnError) {
  // Once passed over as a header or statistics line, so a log lost frames with "0 skipped".
  const struct {
    const char* line;
    const char* error;
  } cases[] = {
      {"abc 1 100 Rx d 1 01", "lap.asc:7: expected a time in seconds, got 'abc'"},
      {"nan 1 100 Rx d 1 01", "lap.asc:7: expected a time in seconds, got 'nan'"},
      {"-5.0 1 100 Rx d 1 01", "lap.asc:7: expected a time in seconds, got '-5.0'"},
      {"1e999 1 100x Tx r", "lap.asc:7: expected a time in seconds, got '1e999'"},
      {"x CANFD 1 Rx 1 0 0 0 0 0", "lap.asc:7: expected a time in seconds, got 'x'"},
      {"0.1 1 100 Qx d 1 01", "lap.asc:7: expected Rx or Tx after the ID, got 'Qx'"},
      // A bad channel before a frame's ID and direction: the frame was dropped without a word.
      {"0.1 1x 100 Rx d 1 01", "lap.asc:7: expected a channel number, got '1x'"},
      {"0.1 -1 100x Tx r", "lap.asc:7: expected a channel number, got '-1'"},
      {"0.1 99999999999999999999 100 Rx d 1 01",
       "lap.asc:7: expected a channel number, got '99999999999999999999'"},
  };
  for (const auto& c : cases) {
    const std::string text = std::string(kHeader) + c.line + "\n";
    canlog::AscScanner scanner(text, "lap.asc");
    canlog::LogFrameView v;
    try {
      scanner.next(&v);
      ADD_FAILURE() << "no error for " << c.line;
    } catch (const canlog::LogParseError& e) {
      EXPECT_STREQ(e.what(), c.error) << c.line;
    }
  }
  // Not frame lines: passed over as before (an event, a statistics line, an odd word).
  for (const char* other :
       {"0.1 1 Statistic: D 0 R 0", "abc 1 Foo Rx d 1 01", "0.1 Start", "0.1 1 100 TxRq d 1 01"}) {
    const std::string text = std::string(kHeader) + other + "\n";
    canlog::AscScanner scanner(text, "lap.asc");
    canlog::LogFrameView v;
    EXPECT_FALSE(scanner.next(&v)) << other;
  }
}

}  // namespace
