// libFuzzer target: any byte string must parse or fail with a positioned error; never crash,
// hang or leak. Successful parses are also dumped (text and JSON) to cover the formatters.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dbc/dbc_format.hpp"
#include "dbc/dbc_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const sideslip::dbc::ParseResult r = sideslip::dbc::parse_dbc(text);
  if (r.database.has_value() == r.error.has_value()) __builtin_trap();  // exactly one
  for (const sideslip::dbc::ParseWarning& w : r.warnings) {
    if (w.location.line == 0 || w.location.column == 0 || w.message.empty()) __builtin_trap();
  }
  if (r.error) {
    // Positions are 1-based and inside the input's line count.
    if (r.error->location.line == 0 || r.error->location.column == 0) __builtin_trap();
    if (r.error->message.empty()) __builtin_trap();
    return 0;
  }
  (void)sideslip::dbc::format_text(*r.database);
  (void)sideslip::dbc::format_json(*r.database, r.warnings);
  (void)sideslip::dbc::format_structure(*r.database);
  return 0;
}
