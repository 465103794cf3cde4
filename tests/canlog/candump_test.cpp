// candump log reader/writer: hand-written lines with hand-derived fields, malformed lines
// with their exact line:column, the writer's exact bytes, and round trips.
#include "canlog/candump.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace {

using sideslip::canlog::CandumpParseError;
using sideslip::canlog::Direction;
using sideslip::canlog::format_candump_line;
using sideslip::canlog::LogFrame;
using sideslip::canlog::parse_candump_line;
using sideslip::canlog::read_candump;
using sideslip::canlog::ReadOptions;
using sideslip::canlog::WriteOptions;

LogFrame parse(const std::string& line) {
  LogFrame f;
  EXPECT_TRUE(parse_candump_line(line, &f, "t.log", 1)) << line;
  return f;
}

std::string hex(const LogFrame& f) {
  std::string s;
  static const char* const kHex = "0123456789ABCDEF";
  for (int i = 0; i < f.timed.frame.len; ++i) {
    s += kHex[f.timed.frame.data[i] >> 4U];
    s += kHex[f.timed.frame.data[i] & 0x0FU];
  }
  return s;
}

TEST(CandumpParse, ClassicStandardFrame) {
  const LogFrame f = parse("(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(f.timed.timestamp_us, 1436509052249713);
  EXPECT_EQ(f.interface_name, "can0");
  EXPECT_EQ(f.timed.frame.id, 0x123U);
  EXPECT_FALSE(f.timed.frame.extended);
  EXPECT_FALSE(f.timed.frame.remote);
  EXPECT_FALSE(f.timed.frame.fd);
  EXPECT_FALSE(f.timed.frame.error);
  EXPECT_EQ(f.timed.frame.len, 4);
  EXPECT_EQ(hex(f), "DEADBEEF");
  EXPECT_EQ(f.direction, Direction::none);
  EXPECT_EQ(f.len8_dlc, 0);
}

TEST(CandumpParse, EmptyDataAndLowerCaseHex) {
  EXPECT_EQ(parse("(0000000000.000000) can0 7ff#").timed.frame.len, 0);
  const LogFrame f = parse("(1.000001) vcan1 1ab#ff0a");
  EXPECT_EQ(f.timed.timestamp_us, 1000001);
  EXPECT_EQ(f.timed.frame.id, 0x1ABU);
  EXPECT_EQ(hex(f), "FF0A");
}

TEST(CandumpParse, NineDecimalsTruncateToMicroseconds) {
  EXPECT_EQ(parse("(1436509052.249713999) can0 123#").timed.timestamp_us, 1436509052249713);
  EXPECT_EQ(parse("(0000000002.000000001) can0 123#").timed.timestamp_us, 2000000);
}

TEST(CandumpParse, ExtendedIds) {
  const LogFrame f = parse("(1436509052.249713) can0 12345678#0102");
  EXPECT_TRUE(f.timed.frame.extended);
  EXPECT_EQ(f.timed.frame.id, 0x12345678U);
  EXPECT_EQ(hex(f), "0102");
  const LogFrame small = parse("(1436509052.249713) can0 00000123#");
  EXPECT_TRUE(small.timed.frame.extended);
  EXPECT_EQ(small.timed.frame.id, 0x123U);
  EXPECT_EQ(parse("(1.000000) can0 1FFFFFFF#").timed.frame.id, 0x1FFFFFFFU);
}

TEST(CandumpParse, RemoteFrames) {
  const LogFrame r = parse("(1.000000) can0 123#R");
  EXPECT_TRUE(r.timed.frame.remote);
  EXPECT_EQ(r.timed.frame.len, 0);
  EXPECT_EQ(parse("(1.000000) can0 123#R5").timed.frame.len, 5);
  EXPECT_EQ(parse("(1.000000) can0 123#r0").timed.frame.len, 0);
  const LogFrame ext = parse("(1.000000) can0 12345678#R8_D");
  EXPECT_TRUE(ext.timed.frame.remote);
  EXPECT_TRUE(ext.timed.frame.extended);
  EXPECT_EQ(ext.timed.frame.len, 8);
  EXPECT_EQ(ext.len8_dlc, 13);
}

TEST(CandumpParse, CanFdWithFlags) {
  const LogFrame f = parse("(1436509052.249713) can0 123##1112233");
  EXPECT_TRUE(f.timed.frame.fd);
  EXPECT_EQ(f.timed.frame.fd_flags, sideslip::hal::kCanFdFlagBrs);
  EXPECT_EQ(hex(f), "112233");
  const LogFrame esi = parse("(1.000000) can0 12345678##3");
  EXPECT_TRUE(esi.timed.frame.extended);
  EXPECT_EQ(esi.timed.frame.fd_flags, 3);
  EXPECT_EQ(esi.timed.frame.len, 0);
  EXPECT_EQ(parse("(1.000000) can0 123##f00").timed.frame.fd_flags, 15);
  const std::string bytes64(128, 'A');
  const LogFrame big = parse("(1.000000) can0 123##0" + bytes64);
  EXPECT_EQ(big.timed.frame.len, 64);
  EXPECT_EQ(big.timed.frame.data[63], 0xAA);
  EXPECT_EQ(parse("(1.000000) can0 123##0" + std::string(24, '5')).timed.frame.len, 12);
}

TEST(CandumpParse, ErrorFrame) {
  const LogFrame f = parse("(1436509052.249718) can0 20000004#0000000000000000");
  EXPECT_TRUE(f.timed.frame.error);
  EXPECT_FALSE(f.timed.frame.extended);
  EXPECT_EQ(f.timed.frame.id, 0x4U);  // error class without CAN_ERR_FLAG
  EXPECT_EQ(f.timed.frame.len, 8);
  EXPECT_EQ(parse("(1.000000) can0 3FFFFFFF#").timed.frame.id, 0x1FFFFFFFU);
}

TEST(CandumpParse, Len8Dlc) {
  const LogFrame f = parse("(1.000000) can0 123#0102030405060708_C");
  EXPECT_EQ(f.timed.frame.len, 8);
  EXPECT_EQ(f.len8_dlc, 12);
  EXPECT_EQ(parse("(1.000000) can0 123#0102030405060708_9").len8_dlc, 9);
  EXPECT_EQ(parse("(1.000000) can0 123#0102030405060708_f").len8_dlc, 15);
}

TEST(CandumpParse, DirectionMarkersAndSpacing) {
  EXPECT_EQ(parse("(1.000000) can0 123#11 R").direction, Direction::rx);
  EXPECT_EQ(parse("(1.000000) can0 123#11 T").direction, Direction::tx);
  EXPECT_EQ(parse("(1.000000) can0 123#R T").direction, Direction::tx);
  const LogFrame padded = parse("(1.000000)   can0\t123#11  R \t");  // candump pads ifnames
  EXPECT_EQ(padded.interface_name, "can0");
  EXPECT_EQ(padded.direction, Direction::rx);
  EXPECT_EQ(parse("(1.000000) can0 123#11   ").direction, Direction::none);
}

TEST(CandumpParse, DotSeparatorsAsCanUtilsAllows) {
  EXPECT_EQ(hex(parse("(1.000000) can0 123#11.22.33")), "112233");
  EXPECT_EQ(hex(parse("(1.000000) can0 123##1.AA.BB")), "AABB");
}

TEST(CandumpParse, CrlfBlankAndCommentLines) {
  LogFrame f;
  EXPECT_TRUE(parse_candump_line("(1.000000) can0 123#11\r", &f));
  EXPECT_EQ(hex(f), "11");
  EXPECT_FALSE(parse_candump_line("", &f));
  EXPECT_FALSE(parse_candump_line(" \t\r", &f));
  EXPECT_FALSE(parse_candump_line("# recorded on the test track", &f));
}

TEST(CandumpRead, MultiLineWithLineNumbers) {
  std::istringstream in(
      "# header\r\n"
      "\r\n"
      "(1.000000) can0 123#11\r\n"
      "(2.000000) can1 456#2233 T\n"
      "\n"
      "(3.000000) can0 789#R2");  // no LF at the end
  const auto result = read_candump(in, "x.log");
  ASSERT_EQ(result.frames.size(), 3U);
  EXPECT_EQ(result.frames[1].interface_name, "can1");
  EXPECT_EQ(result.frames[1].direction, Direction::tx);
  EXPECT_EQ(result.frames[2].timed.frame.len, 2);
  EXPECT_TRUE(result.frames[2].timed.frame.remote);
  EXPECT_EQ(result.skipped_count, 0U);
}

// ---------------------------------------------------------------------------------------------
// Malformed lines: exact column (1-based) of the offending byte.
struct Bad {
  std::string line;
  std::size_t column;
  std::string expected_fragment;
};

class CandumpMalformed : public ::testing::TestWithParam<Bad> {};

TEST_P(CandumpMalformed, ReportsColumnAndExpectation) {
  const Bad& bad = GetParam();
  LogFrame f;
  try {
    parse_candump_line(bad.line, &f, "bad.log", 7);
    FAIL() << "accepted: " << bad.line;
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(e.file(), "bad.log");
    EXPECT_EQ(e.line(), 7U);
    EXPECT_EQ(e.column(), bad.column) << e.what();
    EXPECT_NE(e.expected().find(bad.expected_fragment), std::string::npos) << e.what();
  }
}

// Columns: "(1436509052.249713) can0 " is 25 bytes, so the CAN ID starts in column 26 and the
// byte after "123#" is column 30.
INSTANTIATE_TEST_SUITE_P(
    Lines, CandumpMalformed,
    ::testing::Values(
        Bad{"1436509052.249713 can0 123#11", 1, "'('"},
        Bad{" (1436509052.249713) can0 123#11", 1, "'('"},
        Bad{"(x) can0 123#11", 2, "decimal seconds"},
        Bad{"(99999999999999999999.000000) can0 123#", 2, "64-bit"},
        Bad{"(1436509052) can0 123#11", 12, "'.'"},
        Bad{"(1436509052.24971) can0 123#11", 13, "6 or 9 fractional"},
        Bad{"(1436509052.2497130) can0 123#11", 13, "6 or 9 fractional"},
        Bad{"(1436509052.2497130000) can0 123#11", 13, "6 or 9 fractional"},
        Bad{"(1436509052.249713 can0 123#11", 19, "')'"},
        Bad{"(1436509052.249713)can0 123#11", 20, "whitespace after the timestamp"},
        Bad{"(1436509052.249713)  123#11", 28, "whitespace after the interface"},
        Bad{"(1436509052.249713) can0", 25, "whitespace after the interface"},
        Bad{"(1436509052.249713) can0 ", 26, "CAN ID"},
        Bad{"(1436509052.249713) can0 1234#11", 26, "CAN ID of 3"},
        Bad{"(1436509052.249713) can0 12#11", 26, "CAN ID of 3"},
        Bad{"(1436509052.249713) can0 800#11", 26, "<= 7FF"},
        Bad{"(1436509052.249713) can0 C0000000#", 26, "bits 30 and 31"},
        Bad{"(1436509052.249713) can0 123", 29, "'#'"},
        Bad{"(1436509052.249713) can0 123:11", 29, "'#'"},
        Bad{"(1436509052.249713) can0 123#1", 31, "second hex digit"},
        Bad{"(1436509052.249713) can0 123#1G", 31, "second hex digit"},
        Bad{"(1436509052.249713) can0 123#11G", 32, "whitespace after the frame"},
        Bad{"(1436509052.249713) can0 123#11.", 33, "after '.'"},
        Bad{"(1436509052.249713) can0 123#010203040506070809", 46, "at most 8"},
        Bad{"(1436509052.249713) can0 123#0102_C", 34, "exactly 8"},
        Bad{"(1436509052.249713) can0 123#0102030405060708_8", 47, "raw DLC digit 9-F"},
        Bad{"(1436509052.249713) can0 123#0102030405060708_", 47, "raw DLC digit 9-F"},
        Bad{"(1436509052.249713) can0 123#R9", 31, "length digit 0-8"},
        Bad{"(1436509052.249713) can0 123#RA", 31, "length digit 0-8"},
        Bad{"(1436509052.249713) can0 123#R5_D", 32, "whitespace after the frame"},
        Bad{"(1436509052.249713) can0 123##", 31, "flags"},
        Bad{"(1436509052.249713) can0 123##G11", 31, "flags"},
        Bad{"(1436509052.249713) can0 123##0010203040506070809", 32, "CAN FD length"},
        Bad{"(1436509052.249713) can0 123##0" + std::string(130, '0'), 160, "at most 64"},
        Bad{"(1436509052.249713) can0 20000004##0", 35, "not CAN FD"},
        Bad{"(1436509052.249713) can0 20000004#R", 35, "not remote"},
        Bad{"(1436509052.249713) can0 123#11 X", 33, "direction marker"},
        Bad{"(1436509052.249713) can0 123#11 R x", 35, "after the direction marker"},
        Bad{"(1436509052.249713) can0 123#11 RT", 34, "after the direction marker"},
        Bad{std::string("(1436509052.249713) can0 123#11\x01", 32), 32, "whitespace"},
        Bad{std::string("(1436509052.249713) can\0 123#11", 31), 24, "whitespace after the"}));

TEST(CandumpMalformedMessage, NamesFileLineColumnAndFound) {
  std::istringstream in(
      "# header\n"
      "(1.000000) can0 123#11\n"
      "\n"
      "(1436509052.24971) can0 123#11\n");
  try {
    read_candump(in, "drive.log");
    FAIL() << "accepted a 5-digit fraction";
  } catch (const CandumpParseError& e) {
    EXPECT_STREQ(e.what(),
                 "drive.log:4:13: expected 6 or 9 fractional digits of the timestamp, found "
                 "'24971) can0 123#11'");
    EXPECT_EQ(e.line(), 4U);
  }
}

TEST(CandumpMalformedMessage, NonPrintableBytesAreEscaped) {
  LogFrame f;
  try {
    parse_candump_line(std::string("(1.000000) can0 123#11\x7F\xFF", 24), &f, "b.log", 1);
    FAIL();
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(e.found(), "'\\x7F\\xFF'");
    EXPECT_EQ(e.column(), 23U);
  }
}

TEST(CandumpRead, SkipMalformedCountsAndKeepsDiagnostics) {
  std::istringstream in(
      "(1.000000) can0 123#11\n"
      "garbage\n"
      "(2.000000) can0 123#22\n"
      "(3.000000) can0 123#3\n"
      "(4.000000) can0 123#44\n");
  ReadOptions options;
  options.skip_malformed = true;
  options.max_kept_diagnostics = 1;
  const auto result = read_candump(in, "s.log", options);
  ASSERT_EQ(result.frames.size(), 3U);
  EXPECT_EQ(result.frames[2].timed.timestamp_us, 4000000);
  EXPECT_EQ(result.skipped_count, 2U);
  ASSERT_EQ(result.skipped.size(), 1U);
  EXPECT_EQ(result.skipped[0].line, 2U);
  EXPECT_EQ(result.skipped[0].column, 1U);
  EXPECT_EQ(result.skipped[0].message.rfind("s.log:2:1: expected '('", 0), 0U);
}

TEST(CandumpRead, MissingFileThrowsWithPath) {
  try {
    sideslip::canlog::read_candump_file("/nonexistent/dir/x.log");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.log"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------------------------
// Writer: exact bytes.
LogFrame frame(std::int64_t t_us, std::uint32_t id, std::vector<std::uint8_t> data,
               const char* ifname = "can0") {
  LogFrame f;
  f.timed.timestamp_us = t_us;
  f.interface_name = ifname;
  f.timed.frame.id = id;
  f.timed.frame.len = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.timed.frame.data[i] = data[i];
  return f;
}

TEST(CandumpWrite, ExactCanUtilsFormat) {
  EXPECT_EQ(format_candump_line(frame(1436509052249713, 0x123, {0xDE, 0xAD, 0xBE, 0xEF})),
            "(1436509052.249713) can0 123#DEADBEEF");
  EXPECT_EQ(format_candump_line(frame(5, 0x00A, {})), "(0000000000.000005) can0 00A#");

  LogFrame ext = frame(1000002, 0x12345678, {0x01, 0x02}, "can1");
  ext.timed.frame.extended = true;
  EXPECT_EQ(format_candump_line(ext), "(0000000001.000002) can1 12345678#0102");
  ext.timed.frame.id = 0x5;
  EXPECT_EQ(format_candump_line(ext), "(0000000001.000002) can1 00000005#0102");

  LogFrame rtr = frame(1000000, 0x123, {});
  rtr.timed.frame.remote = true;
  EXPECT_EQ(format_candump_line(rtr), "(0000000001.000000) can0 123#R");
  rtr.timed.frame.len = 5;
  rtr.timed.frame.data[0] = 0x99;  // ignored: remote frames carry no data
  EXPECT_EQ(format_candump_line(rtr), "(0000000001.000000) can0 123#R5");
  rtr.timed.frame.len = 8;
  rtr.len8_dlc = 0xD;
  EXPECT_EQ(format_candump_line(rtr), "(0000000001.000000) can0 123#R8_D");

  LogFrame fd = frame(1000000, 0x123, {0x11, 0x22, 0x33});
  fd.timed.frame.fd = true;
  fd.timed.frame.fd_flags = sideslip::hal::kCanFdFlagBrs;
  EXPECT_EQ(format_candump_line(fd), "(0000000001.000000) can0 123##1112233");
  fd.timed.frame.fd_flags = 0xA;
  fd.timed.frame.len = 0;
  EXPECT_EQ(format_candump_line(fd), "(0000000001.000000) can0 123##A");

  LogFrame err = frame(1436509052249718, 0x4, {0, 0, 0, 0, 0, 0, 0, 0});
  err.timed.frame.error = true;
  EXPECT_EQ(format_candump_line(err), "(1436509052.249718) can0 20000004#0000000000000000");

  LogFrame dlc = frame(1000000, 0x123, {1, 2, 3, 4, 5, 6, 7, 8});
  dlc.len8_dlc = 12;
  EXPECT_EQ(format_candump_line(dlc), "(0000000001.000000) can0 123#0102030405060708_C");

  LogFrame dir = frame(1000000, 0x123, {0xAB});
  dir.direction = Direction::rx;
  EXPECT_EQ(format_candump_line(dir), "(0000000001.000000) can0 123#AB R");
  dir.direction = Direction::tx;
  EXPECT_EQ(format_candump_line(dir), "(0000000001.000000) can0 123#AB T");
}

TEST(CandumpWrite, NineDigitsAndBytesBeyondLen) {
  WriteOptions ns;
  ns.fraction_digits = 9;
  EXPECT_EQ(format_candump_line(frame(1436509052249713, 0x1, {0x01}), ns),
            "(1436509052.249713000) can0 001#01");
  LogFrame f = frame(0, 0x7FF, {0xA1, 0xB2});
  f.timed.frame.data[2] = 0xFF;  // beyond len: never written
  EXPECT_EQ(format_candump_line(f), "(0000000000.000000) can0 7FF#A1B2");
}

TEST(CandumpWrite, WriterStreamsLines) {
  std::ostringstream out;
  sideslip::canlog::write_candump(out, {frame(1, 0x1, {0x01}), frame(2, 0x2, {})});
  EXPECT_EQ(out.str(), "(0000000000.000001) can0 001#01\n(0000000000.000002) can0 002#\n");
}

TEST(CandumpWrite, RejectsUnrepresentableFrames) {
  const auto rejects = [](LogFrame f, const char* why) {
    try {
      format_candump_line(f);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("0x"), std::string::npos) << e.what();
    }
  };
  rejects(frame(0, 0x800, {}), "standard ID exceeds 11 bits");
  LogFrame ext = frame(0, 0x20000000, {});
  ext.timed.frame.extended = true;
  rejects(ext, "extended ID exceeds 29 bits");
  LogFrame nine = frame(0, 0x1, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  rejects(nine, "classic frame longer than 8 bytes");
  LogFrame fd9 = nine;
  fd9.timed.frame.fd = true;
  rejects(fd9, "not a CAN FD length");
  LogFrame fd_rtr = frame(0, 0x1, {});
  fd_rtr.timed.frame.fd = true;
  fd_rtr.timed.frame.remote = true;
  rejects(fd_rtr, "CAN FD has no remote frames");
  LogFrame flags = frame(0, 0x1, {});
  flags.timed.frame.fd = true;
  flags.timed.frame.fd_flags = 16;
  rejects(flags, "FD flags exceed one hex digit");
  LogFrame classic_flags = frame(0, 0x1, {});
  classic_flags.timed.frame.fd_flags = 1;
  rejects(classic_flags, "FD flags on a classic frame");
  LogFrame dlc7 = frame(0, 0x1, {1, 2, 3, 4, 5, 6, 7});
  dlc7.len8_dlc = 9;
  rejects(dlc7, "len8_dlc must be 9..15");
  LogFrame dlc8 = frame(0, 0x1, {1, 2, 3, 4, 5, 6, 7, 8});
  dlc8.len8_dlc = 8;
  rejects(dlc8, "len8_dlc must be 9..15");
  rejects(frame(-1, 0x1, {}), "negative timestamp");
  rejects(frame(0, 0x1, {}, ""), "interface name");
  rejects(frame(0, 0x1, {}, "can 0"), "interface name");
  LogFrame err = frame(0, 0x1, {});
  err.timed.frame.error = true;
  err.timed.frame.extended = true;
  rejects(err, "error frame is classic");
}

// ---------------------------------------------------------------------------------------------
// Round trips.
class Rng {
 public:
  std::uint32_t next(std::uint32_t bound) {
    state_ = state_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::uint32_t>((state_ >> 33U) % bound);
  }

 private:
  std::uint64_t state_{42};
};

std::vector<LogFrame> random_frames(int count) {
  static constexpr std::uint8_t kFdLens[] = {0, 1, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  const char* const ifnames[] = {"can0", "vcan15", "my-bus.1"};
  Rng rng;
  std::vector<LogFrame> out;
  std::int64_t t = 0;
  for (int i = 0; i < count; ++i) {
    LogFrame f;
    t += rng.next(3'000'000);
    f.timed.timestamp_us = t;
    f.interface_name = ifnames[rng.next(3)];
    f.direction = static_cast<Direction>(rng.next(3));
    auto& c = f.timed.frame;
    const std::uint32_t kind = rng.next(6);
    c.extended = rng.next(2) == 1U;
    c.id = c.extended ? rng.next(0x20000000U) : rng.next(0x800U);
    if (kind == 0) {  // FD
      c.fd = true;
      c.fd_flags = static_cast<std::uint8_t>(rng.next(16));
      c.len = kFdLens[rng.next(11)];
    } else if (kind == 1) {  // remote
      c.remote = true;
      c.len = static_cast<std::uint8_t>(rng.next(9));
    } else if (kind == 2) {  // error
      c.error = true;
      c.extended = false;
      c.id = rng.next(0x20000000U);
      c.len = 8;
    } else {
      c.len = static_cast<std::uint8_t>(rng.next(9));
    }
    if (!c.remote) {
      for (int b = 0; b < c.len; ++b) c.data[b] = static_cast<std::uint8_t>(rng.next(256));
    }
    if (!c.fd && !c.error && c.len == 8 && rng.next(3) == 0U) {
      f.len8_dlc = static_cast<std::uint8_t>(9 + rng.next(7));
    }
    out.push_back(f);
  }
  return out;
}

TEST(CandumpRoundTrip, ReadOfWriteGivesFramesBackAndIsDeterministic) {
  const std::vector<LogFrame> frames = random_frames(2000);
  for (const int digits : {6, 9}) {
    WriteOptions options;
    options.fraction_digits = digits;
    std::ostringstream out;
    sideslip::canlog::write_candump(out, frames, options);
    std::istringstream in(out.str());
    const auto back = read_candump(in, "rt.log").frames;
    ASSERT_EQ(back.size(), frames.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ASSERT_EQ(back[i], frames[i]) << "frame " << i << ": " << format_candump_line(frames[i]);
    }
    std::ostringstream again;
    sideslip::canlog::write_candump(again, back, options);
    EXPECT_EQ(again.str(), out.str());
  }
}

TEST(CandumpRoundTrip, CanonicalLinesSurviveReadAndWrite) {
  const std::vector<std::string> lines = {
      "(1436509052.249713) can0 123#DEADBEEF",
      "(1436509052.249713) can0 12345678#0102 R",
      "(0000000000.000000) vcan10 000#",
      "(1436509052.249716) can0 123#R5 T",
      "(1436509052.249716) can0 1FFFFFFF#R8_F",
      "(1436509052.249717) can0 123##1112233",
      "(1436509052.249718) can0 20000004#0000000000000000",
      "(1436509052.249719) can0 123#0102030405060708_C",
  };
  for (const std::string& line : lines) {
    EXPECT_EQ(format_candump_line(parse(line)), line);
  }
}

TEST(CandumpEquality, IgnoresBytesBeyondLenAndRemoteData) {
  LogFrame a = frame(1, 0x1, {0x11, 0x22});
  LogFrame b = a;
  b.timed.frame.data[5] = 0x77;
  EXPECT_EQ(a, b);
  b.timed.frame.data[1] = 0x23;
  EXPECT_NE(a, b);
  LogFrame r1 = frame(1, 0x1, {0x11});
  r1.timed.frame.remote = true;
  LogFrame r2 = r1;
  r2.timed.frame.data[0] = 0x99;
  EXPECT_EQ(r1, r2);
  r2.direction = Direction::tx;
  EXPECT_NE(r1, r2);
}

}  // namespace

namespace {
// A folder opens for reading on Linux: named as one, not a length_error from its "size".
TEST(CandumpFile, AFolderIsNamedAsOne) {
  const std::string folder = ::testing::TempDir();
  try {
    (void)sideslip::canlog::read_candump_file(folder, {});
    FAIL() << "a folder was read as a log";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), folder + ":0: a folder, not a CAN log (candump, ASC or BLF)");
  }
}
}  // namespace
