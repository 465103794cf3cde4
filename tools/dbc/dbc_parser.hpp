// DBC (Vector CAN database) parser for real-world files. Host only.
//
// Accepted grammar (one statement per keyword, free whitespace/newlines, CRLF, UTF-8 BOM):
//   VERSION "text"
//   NS_ : <indented names...>                       (names ignored)
//   BS_ : [baud : btr1 , btr2]                       (ignored)
//   BU_ : node*
//   VAL_TABLE_ name (int "text")* ;
//   BO_ id name : dlc transmitter                    (transmitter: a name, or a number as some
//                                                     generators write it -> warning)
//     SG_ name [M | m<n> | m<n>M] : start|length@(0|1)(+|-) (factor,offset) [min|max] "unit"
//         [receiver (, receiver)*]                   (blank-separated and missing accepted)
//   CM_ ["text" | BU_ node "text" | BO_ id "text" | SG_ id signal "text" | EV_ name "text"
//        | id "text"] ;                              (bare id: message comment -> warning)
//   BA_DEF_ [BU_|BO_|SG_|EV_] "name" (INT|HEX|FLOAT min max | STRING | ENUM "a" (, "b")*) ;
//   BA_DEF_DEF_ "name" (number | "text") ;
//   BA_ "name" [BU_ node | BO_ id | SG_ id signal | EV_ name] (number | "text") ;
//   VAL_ id signal (int "text")* ;                    (VAL_ of environment variables skipped;
//                                                     a missing final ';' -> warning)
//   SIG_VALTYPE_ id signal : (0|1|2) ;               (1 = IEEE float, 2 = IEEE double)
//   SG_MUL_VAL_ id signal multiplexor lo-hi (, lo-hi)* ;
// Strings: \" and \\ are escapes, and a doubled quote "" inside a string is one quote (the form
// canmatrix and CANdb++ write).
// Message IDs: bit 31 flags a 29-bit ID. An ID above 0x7FF without it is taken as extended
// (warning; cantools does the same, canmatrix drops such a message). Bit 30 marks a pseudo
// message (VECTOR__INDEPENDENT_SIG_MSG is 0xC0000000): it is dropped with its references, with
// a warning unless it is that standard pseudo message.
// Known keywords that carry nothing for this model (EV_, BA_DEF_REL_, BU_SG_REL_, SGTYPE_,
// SIG_GROUP_, BO_TX_BU_, ...) are skipped up to their ';'; an unknown keyword is skipped the same
// way with a warning.
// Errors (the file is rejected) carry 1-based line:column (columns count bytes): syntax that
// cannot be read, IDs above 29 bits, DLC > 64, signal lengths outside 1..64, float lengths
// other than 32/64, duplicate message IDs or signal names.
// Warnings (the file is read, the item named is dropped or kept as stated) are what canmatrix
// and cantools tolerate: references to undefined messages, signals, nodes or attributes in
// CM_/VAL_/BA_/BA_DEF_DEF_/SIG_VALTYPE_/SG_MUL_VAL_ (dropped), attribute type mismatches
// (dropped), attributes defined twice (first kept), multiplexed signals without a multiplexor
// and SG_MUL_VAL_ naming a signal that is not one (kept as written / range dropped), a signal
// that does not fit its message's DLC (kept, Signal::fits_message false: the run-time codec
// refuses to map it), unflagged 29-bit IDs, bit-30 pseudo messages, unknown keywords.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sideslip::dbc {

struct Location {
  std::uint32_t line{0};
  std::uint32_t column{0};
};

enum class ByteOrder : std::uint8_t { kLittleEndian, kBigEndian };  // @1 Intel, @0 Motorola
enum class ValueType : std::uint8_t { kInteger, kFloat32, kFloat64 };

enum class MuxRole : std::uint8_t {
  kNone,
  kMultiplexor,             // "M"
  kMultiplexed,             // "m<n>"
  kMultiplexedMultiplexor,  // "m<n>M" (extended multiplexing)
};

struct MuxRange {
  std::uint64_t low{0};
  std::uint64_t high{0};
};

// SG_MUL_VAL_: this signal is present when `multiplexor` has a value in one of `ranges`.
struct ExtendedMux {
  std::string multiplexor;
  std::vector<MuxRange> ranges;
};

struct ValueDescription {
  std::int64_t value{0};
  std::string description;
};

// Attribute value as written: a number (INT/HEX/FLOAT/ENUM index) or a string.
struct AttributeValue {
  bool is_string{false};
  double number{0.0};
  std::string text;
};

enum class AttributeObject : std::uint8_t { kNetwork, kNode, kMessage, kSignal, kEnvVar };
enum class AttributeType : std::uint8_t { kInt, kHex, kFloat, kString, kEnum };

struct AttributeDefinition {
  AttributeObject object{AttributeObject::kNetwork};
  std::string name;
  AttributeType type{AttributeType::kInt};
  double minimum{0.0};
  double maximum{0.0};
  std::vector<std::string> enum_values;
  std::optional<AttributeValue> default_value;
  Location location;
};

using Attributes = std::map<std::string, AttributeValue>;

struct Signal {
  std::string name;
  std::uint32_t start_bit{0};
  std::uint32_t length{0};
  ByteOrder byte_order{ByteOrder::kLittleEndian};
  bool is_signed{false};
  ValueType value_type{ValueType::kInteger};
  double factor{1.0};
  double offset{0.0};
  double minimum{0.0};
  double maximum{0.0};
  std::string unit;
  std::vector<std::string> receivers;
  MuxRole mux_role{MuxRole::kNone};
  std::uint64_t mux_value{0};  // m<n>: n
  std::optional<ExtendedMux> extended_mux;
  std::vector<ValueDescription> value_descriptions;  // VAL_
  std::string comment;
  Attributes attributes;
  Location location;
  bool fits_message{true};  // false: reaches past the DLC (kept with a warning, never decoded)
};

struct Message {
  std::uint32_t id{0};  // without the extended flag
  bool extended{false};
  std::string name;
  std::uint32_t dlc{0};  // payload bytes (CAN FD: up to 64)
  std::string transmitter;
  std::vector<Signal> signals;
  std::string comment;
  Attributes attributes;
  Location location;

  const Signal* find_signal(std::string_view signal_name) const;
};

struct ValueTable {
  std::string name;
  std::vector<ValueDescription> values;
};

struct Node {
  std::string name;
  std::string comment;
  Attributes attributes;
};

struct Database {
  std::string version;
  std::vector<Node> nodes;
  std::vector<ValueTable> value_tables;
  std::vector<Message> messages;
  std::vector<AttributeDefinition> attribute_definitions;
  Attributes attributes;  // network attributes
  std::string comment;    // network comment

  const Message* find_message(std::uint32_t id, bool extended) const;
  const AttributeDefinition* find_attribute_definition(std::string_view name) const;
  // The message's attribute, else the definition's default; nullopt if neither.
  std::optional<AttributeValue> message_attribute(const Message& message,
                                                  std::string_view name) const;
  // Numeric message attribute (e.g. "GenMsgCycleTime"), or fallback.
  double message_number(const Message& message, std::string_view name, double fallback) const;
};

struct ParseError {
  Location location;
  std::string message;  // what was expected / what is wrong
};

// What canmatrix/cantools tolerate: the file is read; the message says what was dropped or how
// the item was taken.
enum class WarningKind : std::uint8_t {
  kUndefinedReference,  // CM_/VAL_/BA_/SIG_VALTYPE_/SG_MUL_VAL_ naming an undefined object
  kAttribute,           // attribute type mismatch, attribute defined twice, no BA_DEF_
  kMultiplexing,        // multiplexed signal without multiplexor, bad SG_MUL_VAL_
  kIdFlags,             // unflagged 29-bit ID, bit-30 pseudo message
  kSignalOutsideMessage,
  kSyntax,  // missing final ';', numeric transmitter, bare-ID comment
  kUnknownKeyword,
};

struct ParseWarning {
  Location location;
  WarningKind kind{WarningKind::kSyntax};
  std::string message;
};

struct ParseResult {
  std::optional<Database> database;
  std::optional<ParseError> error;
  std::vector<ParseWarning> warnings;  // in file order (resolution warnings after syntax ones)
};

// Parses a whole DBC file's text. Never throws for bad input; the error names line:column.
ParseResult parse_dbc(std::string_view text);

// Reads and parses a file; I/O errors come back as an error at 0:0.
ParseResult parse_dbc_file(const std::string& path);

// "file:line:column: message" (the compiler-style form the CLI prints).
std::string format_error(const std::string& file, const ParseError& error);
// "file:line:column: warning: message".
std::string format_warning(const std::string& file, const ParseWarning& warning);

}  // namespace sideslip::dbc
