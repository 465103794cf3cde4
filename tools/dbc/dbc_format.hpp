// Human-readable and JSON dumps of a parsed DBC (`sideslip dbc FILE [--json]`).
//
// Text: one block per message ("0x130 ESC_YawRate ..."), one line per signal with every field
// the parser understood. JSON: {"version", "nodes", "value_tables", "attributes", "messages":
// [{"id", "extended", "name", "dlc", "cycle_time_ms" (null if none), "transmitter", "comment",
// "attributes", "signals": [{"name", "start_bit", "length", "byte_order" ("intel"|"motorola"),
// "signed", "value_type" ("integer"|"float"|"double"), "factor", "offset", "minimum",
// "maximum", "unit", "receivers", "multiplexing" (null or {"role", "value", "extended"}),
// "values", "comment", "attributes"}]}], "warnings": [{"line", "column", "kind", "message"}]}.
// Numbers use the shortest round-trip form.
// Structure (`--dump`): the canonical form tests/dbc/corpus/dump_canmatrix.py prints for
// canmatrix, compared byte for byte by the corpus test:
//   message 0x<ID> <std|ext> <name> dlc=<bytes>
//     signal <name> start=<bit> len=<bits> <intel|motorola> <signed|unsigned> factor=<%.17g>
//       offset=<%.17g> mux=<-|M|m<n>|m<n>M>[[<multiplexor>:<lo>-<hi>,...]]   (one line)
// messages sorted by (extended, ID), signals by (name, start bit); start bits as in the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dbc/dbc_parser.hpp"

namespace sideslip::dbc {

enum class DumpMode : std::uint8_t { kText, kJson, kStructure };

std::string format_text(const Database& db);
std::string format_json(const Database& db, const std::vector<ParseWarning>& warnings = {});
std::string format_structure(const Database& db);
const char* warning_kind_name(WarningKind kind);

// JSON string literal (with quotes): escapes ", \, control bytes; invalid UTF-8 bytes are taken
// as Latin-1 (common in real-world DBC comments) so the output is always valid UTF-8.
std::string json_string(const std::string& s);

// The whole `sideslip dbc` command without the CLI: parses `path`, writes the dump to *out and
// "path:line:column: warning: message" lines (text and structure modes; JSON lists them in
// "warnings") or "path:line:column: message" for an error to *err. Returns the process exit
// code (0 ok, also with warnings; 1 error).
int run_dbc_dump(const std::string& path, DumpMode mode, std::string* out, std::string* err);

}  // namespace sideslip::dbc
