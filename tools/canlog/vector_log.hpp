// Vector CANoe/CANalyzer logs: ASC (text) reader and writer, BLF (binary) reader, and the one
// entry point that reads any supported log chosen by content (host only).
//
// ASC lines read (everything else -- date/base/comment/Begin/End lines, statistics, other
// events -- is passed over; `base dec` and `timestamps relative` are honoured):
//   <t> <channel> <id>[x] <Rx|Tx> d <dlc> <byte>*          classic data frame (dlc bytes)
//   <t> <channel> <id>[x] <Rx|Tx> r [<dlc>]                remote frame
//   <t> CANFD <channel> <Rx|Tx> <id>[x] [<name>] <brs> <esi> <dlc> <len> <byte>*   CAN FD
//   <t> <channel> ErrorFrame ...                            counted as skipped, not kept
// <t> is seconds relative to the start of measurement, which is the date of the
// "Begin Triggerblock <date>" line (else of the "date <date>" line; taken as UTC, millisecond
// resolution; none -> times start at 0); <channel> 1-based (channel N becomes
// interface "can<N-1>"), ids and bytes hex (or decimal under `base dec`); trailing fields
// (Length = ..., BitCount, message duration, CRC, ...) are ignored. A line that starts like a
// CAN frame but does not parse is an error naming file:line -- a bad time ("abc", "nan", "-5.0")
// before "<channel> <id> <Rx|Tx> d|r", a channel that is not a decimal number ("1x", "-1", one
// past 2^64) before "<id> <Rx|Tx> d|r", or a direction other than Rx/Tx before "d"/"r" (TxRq,
// a transmit request, is an event and passed over), included.
//
// BLF (python-can's reader is the reference for the layout): "LOGG" file header (144 bytes,
// start time as SYSTEMTIME taken as UTC; all-zero -> times start at 0, which is what
// python-can writes for timestamps before 1990), then "LOBJ" objects padded to 4 bytes;
// LOG_CONTAINER (10) objects hold further objects, uncompressed or zlib (method 2), possibly split
// across containers. Objects read: CAN_MESSAGE (1), CAN_MESSAGE2 (86), CAN_FD_MESSAGE (100),
// CAN_FD_MESSAGE_64 (101); error objects (2, 73, 104) are counted; other types are passed over.
// Object header v1 or v2; timestamps in 10 us (flag 1) or ns units. Any structure that is truncated
// or inconsistent (bad signature, size smaller than its header or larger than the file, container
// larger than 64 MiB uncompressed, zlib error, length fields beyond the object) is a LogParseError
// naming the byte offset -- never a crash, never a loop without progress.
//
// Writer: the ASC form python-can's ASCWriter writes (header with `base hex  timestamps
// absolute`, times relative to the earliest frame, channel from the interface name's trailing
// number + 1; an error frame as `<t> <channel>  ErrorFrame`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "canlog/candump.hpp"

namespace sideslip::canlog {

enum class LogFormat : std::uint8_t { kUnknown, kCandump, kAsc, kBlf };

// By content: "LOGG" -> BLF; first meaningful line "(" -> candump; a line starting with
// "date ", "base ", "//", "Begin Triggerblock" or an ASC frame line -> ASC.
LogFormat detect_log_format(std::string_view head);
const char* log_format_name(LogFormat format);

// A malformed ASC line (line > 0) or BLF structure (byte_offset into the file).
class LogParseError : public std::runtime_error {
 public:
  LogParseError(const std::string& what, std::size_t line, std::size_t byte_offset)
      : std::runtime_error(what), line_(line), byte_offset_(byte_offset) {}
  std::size_t line() const noexcept { return line_; }
  std::size_t byte_offset() const noexcept { return byte_offset_; }

 private:
  std::size_t line_;
  std::size_t byte_offset_;
};

// Zero-copy ASC reader over a whole log held in memory (a file read in one go): the lines are
// scanned in place, no allocation per line, the interface name of each channel made once. This
// is the one ASC parser (read_asc and read_log use it). next() fills *out with the next frame and
// returns true, or returns false at the end of the text; a malformed frame line throws
// LogParseError ("<file>:<line>: <what>"). out->interface_name points into the scanner: valid
// while the scanner lives (and is not moved).
class AscScanner {
 public:
  AscScanner(std::string_view text, std::string file_name);
  bool next(LogFrameView* out);
  std::size_t line_number() const noexcept { return line_number_; }      // of the last line read
  std::size_t skipped_count() const noexcept { return skipped_count_; }  // ErrorFrame lines

 private:
  class Words;
  bool line(std::string_view s, LogFrameView* out);
  bool classic_frame(std::string_view s, LogFrameView* out);
  std::int64_t absolute_us(std::int64_t t_us);
  void fd_frame(const Words& w, LogFrameView* out);
  void parse_id(std::string_view s, hal::CanFrame* frame) const;
  bool looks_like_id(std::string_view s) const;
  // "<t> <channel> <id> <Rx|Tx> d|r" or "<t> CANFD <channel> <Rx|Tx> ...", whatever <t> is.
  bool frame_shape(const Words& w) const;
  std::uint8_t parse_byte(std::string_view s) const;
  std::string_view interface_for_channel(std::uint64_t channel_1_based);
  [[noreturn]] void fail(const std::string& what) const;

  std::string_view text_;
  std::size_t pos_{0};
  std::string file_name_;
  std::size_t line_number_{0};
  std::size_t skipped_count_{0};
  int base_{16};
  bool relative_{false};
  bool have_frames_{false};
  std::int64_t last_us_{0};
  std::int64_t base_us_{0};
  std::unordered_map<std::uint64_t, std::string> names_;  // channel -> "can<N-1>"
  std::uint64_t last_channel_{0};
  std::string_view last_name_;  // names_[last_channel_], or empty before the first frame
};

ReadResult read_asc(std::string_view text, const std::string& file_name);
ReadResult read_blf(std::string_view bytes, const std::string& file_name);

// The log reader every CLI path uses: reads the file, picks candump/ASC/BLF by content (a file
// that is neither ASC nor BLF is read as candump, so its error names the bad line:column).
// Throws std::runtime_error (file), CandumpParseError or LogParseError.
ReadResult read_log(const std::string& path, LogFormat* format_out = nullptr);

void write_asc(std::ostream& out, const std::vector<LogFrame>& frames);
void write_asc_file(const std::string& path, const std::vector<LogFrame>& frames);

}  // namespace sideslip::canlog
