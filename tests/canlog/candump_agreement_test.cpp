// The zero-copy CandumpScanner (and every reader built on it) against the parser it replaced,
// kept as tests/canlog/reference_candump.hpp: same frames for every line the old parser
// accepted, the same CandumpParseError message (file:line:column, expected, found) for every
// line it rejected. Lines come from the grammar's corners, every truncation and one-byte
// substitution of them, random frames in both timestamp widths, and (candump_stanford_test)
// the whole converted Stanford lap.
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "canlog/candump.hpp"
#include "reference_candump.hpp"

namespace {

using sideslip::canlog::CandumpParseError;
using sideslip::canlog::CandumpScanner;
using sideslip::canlog::Direction;
using sideslip::canlog::LogFrame;
using sideslip::canlog::LogFrameView;
using sideslip::canlog::ReadOptions;

struct Outcome {
  bool record{false};
  bool failed{false};
  LogFrame frame;
  std::string error;
};

Outcome reference_line(const std::string& line) {
  Outcome o;
  try {
    o.record = sideslip::canlog::reference::parse_candump_line(line, &o.frame, "e.log", 3);
  } catch (const CandumpParseError& e) {
    o.failed = true;
    o.error = e.what();
  }
  return o;
}

Outcome new_line(const std::string& line) {
  Outcome o;
  try {
    o.record = sideslip::canlog::parse_candump_line(line, &o.frame, "e.log", 3);
  } catch (const CandumpParseError& e) {
    o.failed = true;
    o.error = e.what();
  }
  return o;
}

// The same line as the third line of a file, read by the scanner (LF, CR LF, or last line).
Outcome scanner_line(const std::string& line, const char* terminator) {
  const std::string text = "# header\n\n" + line + terminator;
  Outcome o;
  try {
    CandumpScanner scanner(text, "e.log");
    LogFrameView v;
    if (scanner.next(&v)) {
      o.record = true;
      o.frame.timed = v.timed;
      o.frame.interface_name = std::string(v.interface_name);
      o.frame.len8_dlc = v.len8_dlc;
      o.frame.direction = v.direction;
      EXPECT_EQ(scanner.line_number(), 3U);
      EXPECT_FALSE(scanner.next(&v));
    }
  } catch (const CandumpParseError& e) {
    o.failed = true;
    o.error = e.what();
  }
  return o;
}

void expect_same(const Outcome& want, const Outcome& got, const std::string& line,
                 const char* who) {
  EXPECT_EQ(got.failed, want.failed) << who << ": " << line << "\n" << want.error << got.error;
  EXPECT_EQ(got.record, want.record) << who << ": " << line;
  EXPECT_EQ(got.error, want.error) << who << ": " << line;
  if (want.record && got.record) {
    EXPECT_EQ(got.frame, want.frame) << who << ": " << line;
  }
}

void expect_agreement(const std::string& line) {
  const Outcome want = reference_line(line);
  expect_same(want, new_line(line), line, "parse_candump_line");
  expect_same(want, scanner_line(line, "\n"), line, "scanner, LF");
  // With CR LF the line the old reader saw (std::getline) ends in that CR.
  expect_same(reference_line(line + "\r"), scanner_line(line, "\r\n"), line, "scanner, CR LF");
  expect_same(want, scanner_line(line, ""), line, "scanner, last line without LF");
}

// Grammar corners, accepted and rejected (the malformed cases of candump_test.cpp and more).
const std::vector<std::string>& corner_lines() {
  static const std::vector<std::string> lines = {
      "(1436509052.249713) can0 123#DEADBEEF",
      "(0000000000.000000) can0 7ff#",
      "(1.000001) vcan1 1ab#ff0a",
      "(1436509052.249713999) can0 123#",
      "(0000000002.000000001) can0 123#",
      "(9223372036853.775807) can0 123#",  // the largest timestamp in 64-bit microseconds
      "(9223372036854.000000) can0 123#",  // one second more: rejected
      "(1436509052.249713) can0 12345678#0102",
      "(1436509052.249713) can0 00000123#",
      "(1.000000) can0 1FFFFFFF#",
      "(1.000000) can0 123#R",
      "(1.000000) can0 123#R5",
      "(1.000000) can0 123#r0",
      "(1.000000) can0 123#R8",
      "(1.000000) can0 12345678#R8_D",
      "(1.000000) can0 123#R8_",
      "(1436509052.249713) can0 123##1112233",
      "(1.000000) can0 12345678##3",
      "(1.000000) can0 123##f00",
      "(1.000000) can0 123##0" + std::string(128, 'A'),
      "(1.000000) can0 123##0" + std::string(24, '5'),
      "(1.000000) can0 123##0" + std::string(26, '5'),
      "(1436509052.249718) can0 20000004#0000000000000000",
      "(1.000000) can0 3FFFFFFF#",
      "(1.000000) can0 123#0102030405060708_C",
      "(1.000000) can0 123#0102030405060708_9",
      "(1.000000) can0 123#0102030405060708_f",
      "(1.000000) can0 123#11 R",
      "(1.000000) can0 123#11 T",
      "(1.000000) can0 123#R T",
      "(1.000000)   can0\t123#11  R \t",
      "(1.000000) can0 123#11   ",
      "(1.000000) can0 123#11.22.33",
      "(1.000000) can0 123##1.AA.BB",
      "",
      " \t",
      "# recorded on the test track",
      "#",
      " # not a comment",
      "\r",
      "1436509052.249713 can0 123#11",
      " (1436509052.249713) can0 123#11",
      "(x) can0 123#11",
      "(99999999999999999999.000000) can0 123#",
      "(1436509052) can0 123#11",
      "(1436509052.24971) can0 123#11",
      "(1436509052.2497130) can0 123#11",
      "(1436509052.2497130000) can0 123#11",
      "(1436509052.249713 can0 123#11",
      "(1436509052.249713)can0 123#11",
      "(1436509052.249713)  123#11",
      "(1436509052.249713) can0",
      "(1436509052.249713) can0 ",
      "(1436509052.249713) can0 1234#11",
      "(1436509052.249713) can0 12#11",
      "(1436509052.249713) can0 123456789#11",
      "(1436509052.249713) can0 800#11",
      "(1436509052.249713) can0 C0000000#",
      "(1436509052.249713) can0 123",
      "(1436509052.249713) can0 123:11",
      "(1436509052.249713) can0 123#1",
      "(1436509052.249713) can0 123#1G",
      "(1436509052.249713) can0 123#11G",
      "(1436509052.249713) can0 123#11.",
      "(1436509052.249713) can0 123#010203040506070809",
      "(1436509052.249713) can0 123#0102_C",
      "(1436509052.249713) can0 123#0102030405060708_8",
      "(1436509052.249713) can0 123#0102030405060708_",
      "(1436509052.249713) can0 123#R9",
      "(1436509052.249713) can0 123#RA",
      "(1436509052.249713) can0 123#R5_D",
      "(1436509052.249713) can0 123##",
      "(1436509052.249713) can0 123##G11",
      "(1436509052.249713) can0 123##0010203040506070809",
      "(1436509052.249713) can0 123##0" + std::string(130, '0'),
      "(1436509052.249713) can0 20000004##0",
      "(1436509052.249713) can0 20000004#R",
      "(1436509052.249713) can0 123#11 X",
      "(1436509052.249713) can0 123#11 R x",
      "(1436509052.249713) can0 123#11 RT",
      std::string("(1436509052.249713) can0 123#11\x01", 32),
      std::string("(1436509052.249713) can\0 123#11", 31),
      std::string("(1436509052.249713) can0 123#11\0", 32),
      std::string("(1.000000) can0 123#11\x7F\xFF", 24),
      "(1.000000) can0 123#11\r",  // CR before the CR of CR LF: an ordinary byte
      "(1.000000) can0\r123#11",
      "(1.000000) can0 123#" + std::string(300, '1'),  // longer than any stack buffer
  };
  return lines;
}

TEST(CandumpAgreement, GrammarCorners) {
  for (const std::string& line : corner_lines()) expect_agreement(line);
}

// Every prefix and every one-byte substitution (by bytes that matter to the grammar) of a
// few full-featured lines: the error columns and messages must match the old parser's.
TEST(CandumpAgreement, EveryTruncationAndSubstitution) {
  const std::vector<std::string> seeds = {
      "(1436509052.249713) can0 123#0102030405060708_C R",
      "(1436509052.249713999) vcan1 1FFFFFFF##3.AA.BB.CC.DD.EE.FF.00.11.22.33.44.55 T",
      "(1436509052.249718) can0 20000004#R8_D",
      "(0000000001.000000) can0 7FF#R8_F",
      "(0000000149.991000) can0 1a0#b21024A5",  // 4 bytes, mixed case (one word of hex)
      "(0000000149.993000) can0 0C2#FE10f2Ff00000000",
      "(1.000000) can0 123##2" + std::string("0123456789abcdefABCDEF9876543210") + "00112233",
  };
  // Bytes next to the edges of the word-wise digit and hex tests ('/' ':' '@' 'G' '`' 'g'),
  // above 0x7F, and the grammar's own.
  const std::string subs = std::string("0789AFafgG@`/:#.R_rTx()\t \r\0\x7F\x80\xB0\xFF", 31);
  std::size_t checked = 0;
  for (const std::string& seed : seeds) {
    for (std::size_t n = 0; n <= seed.size(); ++n) {
      expect_agreement(seed.substr(0, n));
      ++checked;
    }
    for (std::size_t i = 0; i < seed.size(); ++i) {
      for (const char c : subs) {
        std::string line = seed;
        line[i] = c;
        expect_agreement(line);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 5000U);
}

// A multi-line text read at once: the scanner, read_candump(text), read_candump(istream) and
// the streaming CandumpReader all give the reference's frames, or its first error.
void expect_same_read(const std::string& text) {
  std::istringstream ref_in(text);
  const auto ref = sideslip::canlog::reference::read_all(ref_in, "m.log");
  try {
    const auto got = sideslip::canlog::read_candump(std::string_view(text), "m.log");
    EXPECT_FALSE(ref.failed) << ref.error;
    EXPECT_EQ(got.frames, ref.frames);
  } catch (const CandumpParseError& e) {
    EXPECT_TRUE(ref.failed);
    EXPECT_EQ(std::string(e.what()), ref.error);
  }
  try {
    std::istringstream in(text);
    sideslip::canlog::CandumpReader reader(in, "m.log");
    std::vector<LogFrame> frames;
    LogFrame f;
    while (reader.next(&f)) frames.push_back(f);
    EXPECT_FALSE(ref.failed) << ref.error;
    EXPECT_EQ(frames, ref.frames);
  } catch (const CandumpParseError& e) {
    EXPECT_TRUE(ref.failed);
    EXPECT_EQ(std::string(e.what()), ref.error);
  }
}

TEST(CandumpAgreement, MultiLineTexts) {
  expect_same_read("");
  expect_same_read("\n");
  expect_same_read("\n\n\r\n");
  expect_same_read("(1.000000) can0 123#11");
  expect_same_read("(1.000000) can0 123#11\n(2.000000) can1 456#2233 T\r\n# c\n\n(3.0) x");
  expect_same_read("# header\r\n\r\n(1.000000) can0 123#11\r\n(2.000000) can1 456#2233 T\n");
  std::string all;
  for (const std::string& line : corner_lines()) all += line + "\n";
  expect_same_read(all);  // fails at the first bad corner line, as the reference does
}

TEST(CandumpScanner, ViewsPointIntoTheTextAndLinesAreCounted) {
  // The last lines (within 32 bytes of the end) are read from the scanner's padded copy.
  const std::string text =
      "(1.000000) can0 123#11\n\n# c, long enough to keep line 1 out of the copy\n"
      "(2.000000) vcan12 456#R3 T";
  CandumpScanner scanner(text, "v.log");
  LogFrameView v;
  ASSERT_TRUE(scanner.next(&v));
  EXPECT_EQ(v.interface_name, "can0");
  EXPECT_EQ(v.interface_name.data(), text.data() + 11);  // zero-copy: inside the text
  EXPECT_EQ(v.timed.timestamp_us, 1000000);
  EXPECT_EQ(v.timed.frame.id, 0x123U);
  EXPECT_EQ(v.timed.frame.len, 1);
  EXPECT_EQ(v.timed.frame.data[0], 0x11);
  EXPECT_EQ(scanner.line_number(), 1U);
  ASSERT_TRUE(scanner.next(&v));
  EXPECT_EQ(scanner.line_number(), 4U);
  EXPECT_EQ(v.interface_name, "vcan12");
  EXPECT_TRUE(v.timed.frame.remote);
  EXPECT_EQ(v.timed.frame.len, 3);
  EXPECT_EQ(v.direction, Direction::tx);
  EXPECT_FALSE(scanner.next(&v));
  EXPECT_FALSE(scanner.next(&v));
}

TEST(CandumpScanner, SkipMalformedCountsAndKeepsDiagnostics) {
  const std::string text =
      "(1.000000) can0 123#11\n"
      "garbage\n"
      "(2.000000) can0 123#22\r\n"
      "(3.000000) can0 123#3\n"
      "(4.000000) can0 123#44";
  ReadOptions options;
  options.skip_malformed = true;
  options.max_kept_diagnostics = 1;
  CandumpScanner scanner(text, "s.log", options);
  std::vector<std::int64_t> t;
  LogFrameView v;
  while (scanner.next(&v)) t.push_back(v.timed.timestamp_us);
  EXPECT_EQ(t, (std::vector<std::int64_t>{1000000, 2000000, 4000000}));
  EXPECT_EQ(scanner.skipped_count(), 2U);
  ASSERT_EQ(scanner.skipped().size(), 1U);
  EXPECT_EQ(scanner.skipped()[0].message,
            "s.log:2:1: expected '(' starting a timestamp, or '#' starting a comment, found "
            "'garbage'");
}

TEST(CandumpScanner, LineWithLfInsideIsRejectedByTheOneLineApi) {
  LogFrame f;
  try {
    sideslip::canlog::parse_candump_line("(1.000000) can0 123#11\n(2.000000) can0 1#", &f, "l.log",
                                         5);
    FAIL();
  } catch (const CandumpParseError& e) {
    EXPECT_EQ(e.line(), 5U);
    EXPECT_EQ(e.column(), 23U);
  }
}

}  // namespace
