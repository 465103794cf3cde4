// candump log files (can-utils `candump -l` / `-L` format): reader and writer (host only).
//
// Grammar accepted by the reader (EBNF; literals in quotes, case-sensitive unless noted):
//
//   file        = { line } ;                      the last line may lack its LF
//   line        = ( record | comment | blank ) [ CR ] LF ;
//   blank       = { WS } ;
//   comment     = "#" { any byte but LF } ;       sideslip extension (canplayer skips every
//                                                 line not starting with "("; we only skip
//                                                 these, anything else is an error)
//   record      = timestamp WS1 interface WS1 frame [ WS1 direction ] { WS } ;
//   timestamp   = "(" DIGIT { DIGIT } "." ( 6 * DIGIT | 9 * DIGIT ) ")" ;
//                                                 seconds.microseconds, or .nanoseconds (the
//                                                 sub-microsecond digits are truncated)
//   interface   = VISIBLE { VISIBLE } ;           e.g. can0, vcan1 (candump pads it on the
//                                                 left with spaces; WS1 absorbs that)
//   frame       = classic | fd ;
//   classic     = can_id "#" ( remote | data8 [ "_" raw_dlc ] ) ;
//                                                 "_" raw_dlc only after exactly 8 data bytes
//   remote      = ( "R" | "r" ) [ len_digit ] ;   len_digit "0".."8"; "8" may be followed by
//                                                 "_" raw_dlc
//   data8       = { [ "." ] byte } ;              0..8 bytes; "." separators as can-utils allows
//   fd          = can_id "##" HEX data64 ;        HEX = flags nibble (bit 0 BRS, bit 1 ESI)
//   data64      = { [ "." ] byte } ;              0..8, 12, 16, 20, 24, 32, 48 or 64 bytes
//   can_id      = 3 * HEX                         standard, <= 7FF
//               | 8 * HEX ;                       extended, <= 1FFFFFFF; or, with bit
//                                                 0x20000000 (CAN_ERR_FLAG) set, an error
//                                                 frame (classic data only) whose id is the
//                                                 error class (value & 0x1FFFFFFF); bits 30/31
//                                                 must be 0
//   raw_dlc     = "9" | "A".."F" | "a".."f" ;     can-utils len8_dlc: DLC 9..15 on an 8-byte
//                                                 classic frame
//   direction   = "R" | "T" ;                     `candump -x`: received / transmitted
//   byte        = HEX HEX ;   HEX = "0".."9" | "A".."F" | "a".."f" ;
//   WS          = " " | TAB ;   WS1 = WS { WS } ;   VISIBLE = any byte 0x21..0x7E ;
//
// The writer emits exactly what candump writes: "(%010llu.%06llu) <if> <frame>[ R| T]\n",
// upper-case hex, 3-digit standard / 8-digit extended IDs, "R" or "R<len>" for remote frames,
// "##<flags>" for FD, "_<dlc>" for len8_dlc, one space between fields. Same frames, same bytes.
//
// Other readers (checked by tests/canlog/interop_check.py) understand a subset: python-can
// 4.1 reads the FD flags digit as decimal (0-9 only) and keeps error frames only with the
// bus-error class bit 0x80; can-utils 2020.11 (Debian 12) rejects "_<dlc>", and its log2asc
// misreads 9 fractional digits. canplayer needs a CAN socket (AF_CAN) even for stdout=.
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sideslip/hal/can_frame.hpp"

namespace sideslip::canlog {

enum class Direction : std::uint8_t { none, rx, tx };  // none: no `candump -x` marker

// One log record: the portable frame plus what only the log knows.
struct LogFrame {
  hal::TimedCanFrame timed{};  // timestamp_us: microseconds since the Unix epoch
  std::string interface_name;  // e.g. "can0"
  std::uint8_t len8_dlc{0};    // 0 = none; 9..15 = raw DLC of an 8-byte classic frame
  Direction direction{Direction::none};
};

// Equality of what a log can carry: payload bytes beyond len (and all bytes of remote frames)
// do not take part. This is the equality of the round-trip property read(write(x)) == x.
bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b);
bool operator==(const LogFrame& a, const LogFrame& b);
inline bool operator!=(const LogFrame& a, const LogFrame& b) {
  return !(a == b);
}

// A malformed line: where, and what the parser expected there.
class CandumpParseError : public std::runtime_error {
 public:
  CandumpParseError(std::string file, std::size_t line, std::size_t column, std::string expected,
                    std::string found);
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }      // 1-based
  std::size_t column() const noexcept { return column_; }  // 1-based byte column
  const std::string& expected() const noexcept { return expected_; }
  const std::string& found() const noexcept { return found_; }  // printable excerpt

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string expected_;
  std::string found_;
};

// One skipped line when reading with skip_malformed.
struct SkippedLine {
  std::size_t line{0};
  std::size_t column{0};
  std::string message;  // CandumpParseError::what()
};

struct ReadOptions {
  bool skip_malformed{false};             // false: the first malformed line throws
  std::size_t max_kept_diagnostics{100};  // skipped lines beyond this are only counted
};

// A record as the zero-copy reader returns it: interface_name points into the text being
// read, or for the lines in its last 32 bytes into the scanner's copy of them: valid while
// both the text and the scanner live.
struct LogFrameView {
  hal::TimedCanFrame timed{};
  std::string_view interface_name;
  std::uint8_t len8_dlc{0};
  Direction direction{Direction::none};
};

// Parses one line (without its LF; a trailing CR is accepted). Returns false for blank and
// comment lines, true with *out filled for a record. Throws CandumpParseError.
bool parse_candump_line(std::string_view line, LogFrame* out, std::string_view file = "<input>",
                        std::size_t line_number = 1);

// Zero-copy reader over a whole log held in memory (a file read in one go, or mapped): no
// allocation, stream or locale per line. This is the one parser behind every reader below
// (and so behind every CLI path that reads candump). next() returns false at end of input.
// With skip_malformed a bad line is counted and kept as a diagnostic (that path allocates);
// without, the first bad line throws CandumpParseError.
class CandumpScanner {
 public:
  CandumpScanner(std::string_view text, std::string file_name, ReadOptions options = {});
  bool next(LogFrameView* out);
  std::size_t line_number() const noexcept { return line_number_; }  // of the last line read
  std::size_t skipped_count() const noexcept { return skipped_count_; }
  const std::vector<SkippedLine>& skipped() const noexcept { return skipped_; }

 private:
  std::string_view text_;
  // The parser reads a few bytes ahead of the line it parses (whole 8-byte words of the
  // timestamp), so each line must be LF-terminated and followed by readable bytes: the lines
  // of text_[0, body_end_) are (the last of them ends at least kPadding bytes before the end
  // of the text); the rest is copied into tail_, LF-terminated and padded.
  std::size_t body_end_;
  std::string tail_;
  std::size_t tail_end_{0};  // tail_[0, tail_end_) are the lines; then the padding
  std::size_t pos_{0};
  bool in_tail_{false};
  std::string file_name_;
  ReadOptions options_;
  std::size_t line_number_{0};
  std::size_t skipped_count_{0};
  std::vector<SkippedLine> skipped_;
};

// Streaming reader over an istream (one line at a time, for pipes): the same parser.
class CandumpReader {
 public:
  CandumpReader(std::istream& in, std::string file_name, ReadOptions options = {});
  bool next(LogFrame* out);
  std::size_t line_number() const noexcept { return line_number_; }
  std::size_t skipped_count() const noexcept { return skipped_count_; }
  const std::vector<SkippedLine>& skipped() const noexcept { return skipped_; }

 private:
  std::istream& in_;
  std::string file_name_;
  ReadOptions options_;
  std::string buffer_;
  std::size_t line_number_{0};
  std::size_t skipped_count_{0};
  std::vector<SkippedLine> skipped_;
};

struct ReadResult {
  std::vector<LogFrame> frames;
  std::size_t skipped_count{0};
  std::vector<SkippedLine> skipped;  // the first max_kept_diagnostics of them
};

// Reads the whole text in memory (CandumpScanner).
ReadResult read_candump(std::string_view text, const std::string& file_name,
                        const ReadOptions& options = {});
// Reads the whole stream into one buffer, then as above.
ReadResult read_candump(std::istream& in, const std::string& file_name,
                        const ReadOptions& options = {});
// Reads the whole file into one buffer, then as above. Throws std::runtime_error if the file
// cannot be opened or read.
ReadResult read_candump_file(const std::string& path, const ReadOptions& options = {});
// The whole file as one string (what read_candump_file parses; for CandumpScanner callers).
std::string read_text_file(const std::string& path);

struct WriteOptions {
  int fraction_digits{6};  // 6 (candump) or 9 (nanoseconds, last three digits 000)
};

// Formats one record without the LF. Throws std::invalid_argument naming the frame ID if the
// frame cannot be represented (ID out of range, bad length, flag conflicts, empty interface
// name or one containing whitespace, negative timestamp, ...).
std::string format_candump_line(const LogFrame& frame, const WriteOptions& options = {});

class CandumpWriter {
 public:
  explicit CandumpWriter(std::ostream& out, WriteOptions options = {});
  void write(const LogFrame& frame);  // one line with LF; throws as format_candump_line
  std::size_t written() const noexcept { return written_; }

 private:
  std::ostream& out_;
  WriteOptions options_;
  std::size_t written_{0};
};

void write_candump(std::ostream& out, const std::vector<LogFrame>& frames,
                   const WriteOptions& options = {});
// Throws std::runtime_error if the file cannot be written.
void write_candump_file(const std::string& path, const std::vector<LogFrame>& frames,
                        const WriteOptions& options = {});

}  // namespace sideslip::canlog
