// Fuzzes the candump reader with arbitrary bytes. Besides "no crash, no hang, no leak, no UB",
// it checks the reader's contract:
//   * strict mode either returns frames or throws CandumpParseError with a line/column that
//     lies inside the input; no other exception type;
//   * skip mode never throws, reads the same frames as strict mode when strict mode succeeds,
//     and accounts for every line (frames + skipped <= lines);
//   * the reader agrees with the parser it replaced (tests/canlog/reference_candump.hpp): per
//     line the same record or the same error message, and the same strict-mode result;
//   * everything the reader accepts, the writer can write, and reading that back gives the
//     same frame (round trip), and writing is deterministic.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "../../canlog/reference_candump.hpp"
#include "canlog/candump.hpp"

namespace {

using sideslip::canlog::CandumpParseError;
using sideslip::canlog::LogFrame;

void check(bool ok) {
  if (!ok) std::abort();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::vector<std::string> lines = split_lines(text);

  sideslip::canlog::ReadOptions skip;
  skip.skip_malformed = true;
  skip.max_kept_diagnostics = 4;
  std::istringstream skip_in(text);
  const auto lenient = sideslip::canlog::read_candump(skip_in, "fuzz.log", skip);
  check(lenient.frames.size() + lenient.skipped_count <= lines.size());
  check(lenient.skipped.size() <= skip.max_kept_diagnostics);

  std::istringstream strict_in(text);
  try {
    const auto strict = sideslip::canlog::read_candump(strict_in, "fuzz.log");
    check(lenient.skipped_count == 0);
    check(strict.frames == lenient.frames);
  } catch (const CandumpParseError& e) {
    check(lenient.skipped_count > 0);
    check(e.line() >= 1 && e.line() <= lines.size());
    check(e.column() >= 1 && e.column() <= lines[e.line() - 1].size() + 1);
  }

  // Differential: line by line, then the whole text in strict mode.
  for (const std::string& line : lines) {
    LogFrame want;
    LogFrame got;
    std::string want_error;
    std::string got_error;
    bool want_record = false;
    bool got_record = false;
    try {
      want_record = sideslip::canlog::reference::parse_candump_line(line, &want, "f.log", 2);
    } catch (const CandumpParseError& e) {
      want_error = e.what();
    }
    try {
      got_record = sideslip::canlog::parse_candump_line(line, &got, "f.log", 2);
    } catch (const CandumpParseError& e) {
      got_error = e.what();
    }
    check(want_record == got_record && want_error == got_error);
    check(!want_record || want == got);
  }
  std::istringstream ref_in(text);
  const auto ref = sideslip::canlog::reference::read_all(ref_in, "fuzz.log");
  check(ref.failed == (lenient.skipped_count > 0));
  if (!ref.failed) check(ref.frames == lenient.frames);

  for (const LogFrame& frame : lenient.frames) {
    const std::string line = sideslip::canlog::format_candump_line(frame);  // must not throw
    LogFrame back;
    check(sideslip::canlog::parse_candump_line(line, &back));
    check(back == frame);
    check(sideslip::canlog::format_candump_line(back) == line);
  }
  return 0;
}
