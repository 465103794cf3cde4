// Human-readable and JSON dumps of a parsed DBC (`sideslip dbc FILE [--json]`).
//
// Text: one block per message ("0x130 ESC_YawRate ..."), one line per signal with every field
// the parser understood. JSON: {"version", "nodes", "value_tables", "attributes", "messages":
// [{"id", "extended", "name", "dlc", "cycle_time_ms" (null if none), "transmitter", "comment",
// "attributes", "signals": [{"name", "start_bit", "length", "byte_order" ("intel"|"motorola"),
// "signed", "value_type" ("integer"|"float"|"double"), "factor", "offset", "minimum",
// "maximum", "unit", "receivers", "multiplexing" (null or {"role", "value", "extended"}),
// "values", "comment", "attributes"}]}]}. Numbers use the shortest round-trip form.
#pragma once

#include <string>

#include "dbc/dbc_parser.hpp"

namespace sideslip::dbc {

std::string format_text(const Database& db);
std::string format_json(const Database& db);

// JSON string literal (with quotes): escapes ", \, control bytes; invalid UTF-8 bytes are taken
// as Latin-1 (common in real-world DBC comments) so the output is always valid UTF-8.
std::string json_string(const std::string& s);

// The whole `sideslip dbc` command without the CLI: parses `path`, writes the dump to *out or
// "path:line:column: message" to *err. Returns the process exit code (0 ok, 1 error).
int run_dbc_dump(const std::string& path, bool json, std::string* out, std::string* err);

}  // namespace sideslip::dbc
