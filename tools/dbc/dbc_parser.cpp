// DBC parser: a byte lexer and a flat statement parser (no recursion, every loop consumes a
// token), then a validation pass. Grammar: see dbc_parser.hpp.
#include "dbc/dbc_parser.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include <fmt/format.h>

namespace sideslip::dbc {

const Signal* Message::find_signal(std::string_view signal_name) const {
  for (const Signal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const Message* Database::find_message(std::uint32_t id, bool extended) const {
  for (const Message& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const AttributeDefinition* Database::find_attribute_definition(std::string_view name) const {
  for (const AttributeDefinition& d : attribute_definitions) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

std::optional<AttributeValue> Database::message_attribute(const Message& message,
                                                          std::string_view name) const {
  const auto it = message.attributes.find(std::string(name));
  if (it != message.attributes.end()) return it->second;
  const AttributeDefinition* def = find_attribute_definition(name);
  if (def != nullptr && def->object == AttributeObject::kMessage) return def->default_value;
  return std::nullopt;
}

double Database::message_number(const Message& message, std::string_view name,
                                double fallback) const {
  const std::optional<AttributeValue> v = message_attribute(message, name);
  if (!v || v->is_string) return fallback;
  return v->number;
}

std::string format_error(const std::string& file, const ParseError& error) {
  return fmt::format("{}:{}:{}: {}", file, error.location.line, error.location.column,
                     error.message);
}

std::string format_warning(const std::string& file, const ParseWarning& warning) {
  return fmt::format("{}:{}:{}: warning: {}", file, warning.location.line, warning.location.column,
                     warning.message);
}

namespace {

// The pseudo message some editors use to hold signals that belong to no message.
constexpr std::uint64_t kIndependentSignalsId = 0xC0000000ULL;
constexpr std::uint32_t kExtendedFlag = 0x80000000U;
constexpr std::uint32_t kPseudoFlag = 0x40000000U;  // Vector: pseudo message, no frame
constexpr std::uint32_t kMaxDlc = 64U;

enum class TokenKind : std::uint8_t { kIdent, kNumber, kString, kPunct, kEnd };

struct Token {
  TokenKind kind{TokenKind::kEnd};
  std::string text;  // identifier / number spelling, unescaped string, or the punctuation byte
  Location loc;
};

struct Failure {
  ParseError error;
};

[[noreturn]] void fail(Location loc, std::string message) {
  throw Failure{ParseError{loc, std::move(message)}};
}

std::string describe(const Token& t) {
  switch (t.kind) {
    case TokenKind::kIdent:
      return fmt::format("'{}'", t.text);
    case TokenKind::kNumber:
      return fmt::format("number {}", t.text);
    case TokenKind::kString: {
      std::string shown = t.text.substr(0, 24);
      for (char& c : shown) {
        if (static_cast<unsigned char>(c) < 0x20U) c = ' ';
      }
      return fmt::format("string \"{}{}\"", shown, t.text.size() > 24 ? "..." : "");
    }
    case TokenKind::kPunct: {
      const auto c = static_cast<unsigned char>(t.text[0]);
      if (c < 0x20U || c >= 0x7FU) return fmt::format("byte 0x{:02X}", c);
      return fmt::format("'{}'", t.text);
    }
    case TokenKind::kEnd:
      break;
  }
  return "end of file";
}

bool is_ident_start(unsigned char c) {
  return std::isalpha(c) != 0 || c == '_';
}
bool is_ident_char(unsigned char c) {
  return std::isalnum(c) != 0 || c == '_';
}
bool is_digit(unsigned char c) {
  return c >= '0' && c <= '9';
}

// Splits the text into tokens. Line breaks: LF, CRLF or lone CR.
class Lexer {
 public:
  explicit Lexer(std::string_view text) : text_(text) {
    if (text_.size() >= 3 && text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 BOM
  }

  std::vector<Token> run() {
    std::vector<Token> tokens;
    while (true) {
      skip_space();
      Token t;
      t.loc = {line_, column_};
      if (pos_ >= text_.size()) {
        tokens.push_back(std::move(t));
        return tokens;
      }
      const auto c = static_cast<unsigned char>(text_[pos_]);
      if (is_ident_start(c)) {
        t.kind = TokenKind::kIdent;
        const std::size_t begin = pos_;
        while (pos_ < text_.size() && is_ident_char(static_cast<unsigned char>(text_[pos_]))) {
          advance();
        }
        t.text = std::string(text_.substr(begin, pos_ - begin));
      } else if (is_digit(c) || (c == '.' && pos_ + 1 < text_.size() &&
                                 is_digit(static_cast<unsigned char>(text_[pos_ + 1])))) {
        t.kind = TokenKind::kNumber;
        t.text = lex_number();
      } else if (c == '"') {
        t.kind = TokenKind::kString;
        t.text = lex_string(t.loc);
      } else {
        t.kind = TokenKind::kPunct;
        t.text = std::string(1, static_cast<char>(c));
        advance();
      }
      tokens.push_back(std::move(t));
    }
  }

 private:
  unsigned char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? static_cast<unsigned char>(text_[pos_ + ahead]) : 0U;
  }

  void advance() {
    const char c = text_[pos_++];
    if (c == '\n' || (c == '\r' && peek() != '\n')) {
      ++line_;
      column_ = 1;
    } else if (c != '\r') {
      ++column_;
    }
  }

  void skip_space() {
    while (pos_ < text_.size()) {
      const unsigned char c = peek();
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
        advance();
      } else if (c == '/' && peek(1) == '/') {  // tolerated: some generators emit // comments
        while (pos_ < text_.size() && peek() != '\n' && peek() != '\r') advance();
      } else {
        return;
      }
    }
  }

  std::string lex_number() {
    const std::size_t begin = pos_;
    if (peek() == '0' && (peek(1) == 'x' || peek(1) == 'X') && std::isxdigit(peek(2)) != 0) {
      advance();
      advance();
      while (std::isxdigit(peek()) != 0) advance();
      return std::string(text_.substr(begin, pos_ - begin));
    }
    while (is_digit(peek())) advance();
    if (peek() == '.') {
      advance();
      while (is_digit(peek())) advance();
    }
    if ((peek() == 'e' || peek() == 'E') &&
        (is_digit(peek(1)) || ((peek(1) == '+' || peek(1) == '-') && is_digit(peek(2))))) {
      advance();
      if (peek() == '+' || peek() == '-') advance();
      while (is_digit(peek())) advance();
    }
    return std::string(text_.substr(begin, pos_ - begin));
  }

  // Strings may span lines; \" and \\ are escapes; CRLF inside becomes LF.
  std::string lex_string(Location start) {
    advance();  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail(start, "unterminated string (missing closing '\"')");
      const unsigned char c = peek();
      if (c == '"' && peek(1) == '"') {
        // A doubled quote inside a string is one literal quote (canmatrix, CANdb++).
        advance();
        advance();
        out.push_back('"');
        continue;
      }
      if (c == '"') {
        advance();
        return out;
      }
      if (c == '\\' && (peek(1) == '"' || peek(1) == '\\')) {
        advance();
        out.push_back(static_cast<char>(peek()));
        advance();
        continue;
      }
      if (c == '\r') {
        advance();
        if (peek() == '\n') advance();
        out.push_back('\n');
        continue;
      }
      out.push_back(static_cast<char>(c));
      advance();
    }
  }

  std::string_view text_;
  std::size_t pos_{0};
  std::uint32_t line_{1};
  std::uint32_t column_{1};
};

// DBC message IDs: bit 31 flags a 29-bit ID. Real-world files (e.g. opendbc) also write 29-bit
// IDs without the flag; any ID above 0x7FF cannot be standard, so it is taken as extended.
std::pair<std::uint32_t, bool> normalize_id(std::uint64_t raw) {
  const auto v = static_cast<std::uint32_t>(raw);
  if ((v & kExtendedFlag) != 0U) return {v & ~kExtendedFlag, true};
  return {v, v > 0x7FFU};
}

bool is_pseudo_id(std::uint64_t raw) {
  return raw <= 0xFFFFFFFFULL && (raw & kPseudoFlag) != 0U;
}

bool is_statement_keyword(const std::string& s) {
  static const char* const kKeywords[] = {"VERSION",      "NS_",
                                          "BS_",          "BU_",
                                          "BO_",          "SG_",
                                          "VAL_TABLE_",   "VAL_",
                                          "CM_",          "BA_DEF_",
                                          "BA_DEF_DEF_",  "BA_",
                                          "SIG_VALTYPE_", "SG_MUL_VAL_",
                                          "EV_",          "ENVVAR_DATA_",
                                          "BA_DEF_REL_",  "BA_DEF_DEF_REL_",
                                          "BA_REL_",      "BU_SG_REL_",
                                          "BU_EV_REL_",   "BU_BO_REL_",
                                          "SGTYPE_",      "SGTYPE_VAL_",
                                          "SIG_GROUP_",   "SIG_TYPE_REF_",
                                          "BO_TX_BU_",    "BA_DEF_SGTYPE_",
                                          "BA_SGTYPE_",   "SIGTYPE_VALTYPE_",
                                          "CAT_DEF_",     "CAT_",
                                          "FILTER",       "NS_DESC_",
                                          "EV_DATA_"};
  return std::any_of(std::begin(kKeywords), std::end(kKeywords),
                     [&](const char* k) { return s == k; });
}

// Statements whose targets are resolved after the whole file is read (any order is legal).
enum class Target : std::uint8_t { kNetwork, kNode, kMessage, kSignal, kEnvVar };

struct PendingRef {
  Target target{Target::kNetwork};
  std::uint64_t message_id{0};  // as written (with bit 31)
  std::string name;             // node / signal / env var
  Location loc;                 // of the object reference
};

struct PendingComment {
  PendingRef ref;
  std::string text;
};

struct PendingAttribute {
  PendingRef ref;
  std::string name;
  Location name_loc;
  AttributeValue value;
  Location value_loc;
};

struct PendingDefault {
  std::string name;
  Location name_loc;
  AttributeValue value;
};

struct PendingValues {
  PendingRef ref;
  std::vector<ValueDescription> values;
};

struct PendingValType {
  PendingRef ref;
  std::uint64_t type{0};
  Location type_loc;
};

struct PendingExtMux {
  PendingRef ref;
  std::string multiplexor;
  Location multiplexor_loc;
  std::vector<MuxRange> ranges;
};

class Parser {
 public:
  explicit Parser(std::vector<Token> tokens) : t_(std::move(tokens)) {}

  Database run() {
    while (peek().kind != TokenKind::kEnd) statement();
    resolve();
    validate();
    return std::move(db_);
  }

  std::vector<ParseWarning> take_warnings() { return std::move(warnings_); }

 private:
  void warn(Location loc, WarningKind kind, std::string message) {
    warnings_.push_back(ParseWarning{loc, kind, std::move(message)});
  }

  // ---- token helpers ----
  const Token& peek(std::size_t ahead = 0) const {
    const std::size_t i = std::min(i_ + ahead, t_.size() - 1);
    return t_[i];
  }
  const Token& next() {
    const Token& t = t_[i_];
    if (i_ + 1 < t_.size()) ++i_;
    return t;
  }
  bool peek_punct(char c) const { return peek().kind == TokenKind::kPunct && peek().text[0] == c; }
  bool peek_ident(const char* s) const {
    return peek().kind == TokenKind::kIdent && peek().text == s;
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail(peek().loc, fmt::format("expected {}, got {}", what, describe(peek())));
  }
  void expect_punct(char c, const char* context) {
    if (!peek_punct(c)) expected(fmt::format("'{}' {}", c, context));
    next();
  }
  std::string expect_ident(const char* what) {
    if (peek().kind != TokenKind::kIdent) expected(what);
    return next().text;
  }
  std::string expect_string(const char* what) {
    if (peek().kind != TokenKind::kString) expected(what);
    return next().text;
  }
  std::uint64_t expect_uint(const char* what) {
    const Token& t = peek();
    std::uint64_t v = 0;
    if (t.kind != TokenKind::kNumber || !parse_uint(t.text, &v)) expected(what);
    next();
    return v;
  }
  std::int64_t expect_int(const char* what) {
    bool negative = false;
    if (peek_punct('-') || peek_punct('+')) negative = next().text[0] == '-';
    const Token& t = peek();
    std::uint64_t v = 0;
    const std::uint64_t limit =
        negative ? std::uint64_t{1} << 63U : static_cast<std::uint64_t>(INT64_MAX);
    if (t.kind != TokenKind::kNumber || !parse_uint(t.text, &v)) expected(what);
    if (v > limit) fail(t.loc, fmt::format("{} {} is out of the 64-bit range", what, t.text));
    next();
    if (negative) return v == (std::uint64_t{1} << 63U) ? INT64_MIN : -static_cast<std::int64_t>(v);
    return static_cast<std::int64_t>(v);
  }
  double expect_number(const char* what) {
    bool negative = false;
    if (peek_punct('-') || peek_punct('+')) negative = next().text[0] == '-';
    const Token& t = peek();
    double v = 0.0;
    if (t.kind != TokenKind::kNumber) expected(what);
    if (!parse_double(t.text, &v))
      fail(t.loc, fmt::format("{} {} is not a finite number", what, t.text));
    next();
    return negative ? -v : v;
  }
  AttributeValue expect_attribute_value() {
    AttributeValue v;
    if (peek().kind == TokenKind::kString) {
      v.is_string = true;
      v.text = next().text;
    } else {
      v.number = expect_number("an attribute value (number or string)");
    }
    return v;
  }

  static bool parse_uint(const std::string& s, std::uint64_t* v) {
    const char* first = s.data();
    const char* last = s.data() + s.size();
    int base = 10;
    if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
      first += 2;
      base = 16;
    }
    const auto r = std::from_chars(first, last, *v, base);
    return r.ec == std::errc() && r.ptr == last;
  }
  static bool parse_double(const std::string& s, double* v) {
    std::uint64_t u = 0;
    if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
      if (!parse_uint(s, &u)) return false;
      *v = static_cast<double>(u);
      return true;
    }
    const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
  }

  // ---- statements ----
  void statement() {
    const Token& kw = peek();
    if (kw.kind != TokenKind::kIdent) expected("a keyword (VERSION, BO_, SG_, CM_, BA_, ...)");
    const std::string k = next().text;
    if (k == "VERSION") {
      db_.version = expect_string("the version string after VERSION");
    } else if (k == "NS_") {
      expect_punct(':', "after NS_");
      // New-symbol names are indented; a statement keyword in column 1 ends the list.
      while (peek().kind == TokenKind::kIdent &&
             (peek().loc.column > 1 || !is_statement_keyword(peek().text))) {
        next();
      }
    } else if (k == "BS_") {
      expect_punct(':', "after BS_");
      if (peek().kind == TokenKind::kNumber) {
        expect_uint("the baud rate");
        if (peek_punct(':')) {
          next();
          expect_uint("BTR1");
          expect_punct(',', "between BTR1 and BTR2");
          expect_uint("BTR2");
        }
      }
    } else if (k == "BU_") {
      expect_punct(':', "after BU_");
      while (peek().kind == TokenKind::kIdent && !is_statement_keyword(peek().text)) {
        Node n;
        n.name = next().text;
        db_.nodes.push_back(std::move(n));
      }
    } else if (k == "VAL_TABLE_") {
      ValueTable vt;
      vt.name = expect_ident("the value table name");
      vt.values = value_pairs();
      db_.value_tables.push_back(std::move(vt));
    } else if (k == "BO_") {
      message(kw.loc);
    } else if (k == "SG_") {
      fail(kw.loc, "SG_ outside a message: signals must follow their BO_ line");
    } else if (k == "CM_") {
      comment();
    } else if (k == "BA_DEF_") {
      attribute_definition(kw.loc);
    } else if (k == "BA_DEF_DEF_") {
      PendingDefault d;
      d.name_loc = peek().loc;
      d.name = expect_string("the attribute name (a string) after BA_DEF_DEF_");
      d.value = expect_attribute_value();
      expect_punct(';', "at the end of BA_DEF_DEF_");
      defaults_.push_back(std::move(d));
    } else if (k == "BA_") {
      attribute();
    } else if (k == "VAL_") {
      if (peek().kind != TokenKind::kNumber) {  // VAL_ of an environment variable
        skip_statement();
        return;
      }
      PendingValues v;
      v.ref = message_or_signal_ref(true);
      v.values = value_pairs();
      values_.push_back(std::move(v));
    } else if (k == "SIG_VALTYPE_") {
      PendingValType v;
      v.ref = message_or_signal_ref(true);
      if (peek_punct(':')) next();
      v.type_loc = peek().loc;
      v.type = expect_uint("the value type (0 integer, 1 float, 2 double)");
      expect_punct(';', "at the end of SIG_VALTYPE_");
      valtypes_.push_back(std::move(v));
    } else if (k == "SG_MUL_VAL_") {
      extended_mux();
    } else {
      if (!is_statement_keyword(k)) {
        warn(kw.loc, WarningKind::kUnknownKeyword,
             fmt::format("unknown keyword '{}'; skipped up to its ';'", k));
      }
      skip_statement();
    }
  }

  // Unknown statement: up to its ';', or to the next statement keyword in column 1.
  void skip_statement() {
    while (peek().kind != TokenKind::kEnd) {
      if (peek_punct(';')) {
        next();
        return;
      }
      if (peek().kind == TokenKind::kIdent && peek().loc.column == 1 &&
          is_statement_keyword(peek().text)) {
        return;
      }
      next();
    }
  }

  std::vector<ValueDescription> value_pairs() {
    std::vector<ValueDescription> out;
    while (!peek_punct(';')) {
      if (peek().kind == TokenKind::kEnd ||
          (peek().kind == TokenKind::kIdent && is_statement_keyword(peek().text))) {
        warn(peek().loc, WarningKind::kSyntax,
             "missing ';' at the end of the value list; the list ends here");
        return out;
      }
      ValueDescription vd;
      vd.value = expect_int("an integer value or ';'");
      vd.description = expect_string("the value's description (a string)");
      out.push_back(std::move(vd));
    }
    next();
    return out;
  }

  PendingRef message_or_signal_ref(bool with_signal) {
    PendingRef r;
    r.loc = peek().loc;
    r.target = with_signal ? Target::kSignal : Target::kMessage;
    r.message_id = expect_uint("a message ID");
    if (with_signal) {
      r.loc = peek().loc;
      r.name = expect_ident("a signal name");
    }
    return r;
  }

  void message(Location loc) {
    Message m;
    m.location = loc;
    const Location id_loc = peek().loc;
    const std::uint64_t raw_id = expect_uint("the message ID after BO_");
    m.name = expect_ident("the message name");
    expect_punct(':', "after the message name");
    const Location dlc_loc = peek().loc;
    const std::uint64_t dlc = expect_uint("the message length (DLC, bytes)");
    if (peek().kind == TokenKind::kNumber) {
      warn(peek().loc, WarningKind::kSyntax,
           fmt::format("transmitter of message '{}' is the number {}, not a node name; kept as "
                       "text",
                       m.name, peek().text));
      m.transmitter = next().text;
    } else {
      m.transmitter = expect_ident("the transmitting node (or Vector__XXX)");
    }
    if (raw_id > 0xFFFFFFFFULL) fail(id_loc, fmt::format("message ID {} exceeds 32 bits", raw_id));
    const bool independent = is_pseudo_id(raw_id);
    if (independent && raw_id != kIndependentSignalsId) {
      warn(id_loc, WarningKind::kIdFlags,
           fmt::format("message '{}' has ID 0x{:X} with flag bit 30 set (a pseudo message, no "
                       "frame); dropped with its signals",
                       m.name, raw_id));
    }
    if (!independent) {
      const auto [id, extended] = normalize_id(raw_id);
      m.extended = extended;
      if (extended && (raw_id & kExtendedFlag) == 0U && id <= 0x1FFFFFFFU) {
        warn(id_loc, WarningKind::kIdFlags,
             fmt::format("message '{}' ID 0x{:X} is above 0x7FF without the extended flag (bit "
                         "31); taken as a 29-bit ID",
                         m.name, id));
      }
      if (id > 0x1FFFFFFFU) {
        fail(id_loc, fmt::format("extended message ID 0x{:X} exceeds 29 bits", id));
      }
      m.id = id;
      if (dlc > kMaxDlc) fail(dlc_loc, fmt::format("DLC {} exceeds {} bytes", dlc, kMaxDlc));
      m.dlc = static_cast<std::uint32_t>(dlc);
    }
    while (peek_ident("SG_")) {
      const Location sg_loc = next().loc;
      Signal s = signal(sg_loc);
      if (!independent) m.signals.push_back(std::move(s));
    }
    if (!independent) db_.messages.push_back(std::move(m));
  }

  Signal signal(Location loc) {
    Signal s;
    s.location = loc;
    s.name = expect_ident("the signal name after SG_");
    if (peek().kind == TokenKind::kIdent) mux_indicator(&s);
    expect_punct(':', "after the signal name (or its multiplexer indicator)");
    s.start_bit = checked_u32(expect_uint("the start bit"));
    expect_punct('|', "between start bit and length");
    s.length = checked_u32(expect_uint("the signal length in bits"));
    expect_punct('@', "before the byte order");
    const Token& order = peek();
    if (order.kind != TokenKind::kNumber || (order.text != "0" && order.text != "1")) {
      expected("byte order 0 (Motorola) or 1 (Intel) after '@'");
    }
    s.byte_order = next().text == "1" ? ByteOrder::kLittleEndian : ByteOrder::kBigEndian;
    if (!peek_punct('+') && !peek_punct('-')) expected("'+' (unsigned) or '-' (signed)");
    s.is_signed = next().text == "-";
    expect_punct('(', "before the factor");
    s.factor = expect_number("the factor");
    expect_punct(',', "between factor and offset");
    s.offset = expect_number("the offset");
    expect_punct(')', "after the offset");
    expect_punct('[', "before the minimum");
    s.minimum = expect_number("the minimum");
    expect_punct('|', "between minimum and maximum");
    s.maximum = expect_number("the maximum");
    expect_punct(']', "after the maximum");
    s.unit = expect_string("the unit (a string, may be empty)");
    // Receivers are comma separated; some writers separate them with blanks, and some omit
    // them (then the next token is on a later line).
    std::uint32_t line = t_[i_ - 1].loc.line;
    if (peek().kind == TokenKind::kEnd || peek().loc.line != line) return s;
    s.receivers.push_back(expect_ident("a receiving node (or Vector__XXX)"));
    line = t_[i_ - 1].loc.line;
    while (peek_punct(',') || (peek().kind == TokenKind::kIdent && peek().loc.line == line &&
                               !is_statement_keyword(peek().text))) {
      if (peek_punct(',')) next();
      line = peek().loc.line;
      s.receivers.push_back(expect_ident("a receiving node after ','"));
    }
    return s;
  }

  // Oversized values saturate; validate() then reports the signal as not fitting.
  static std::uint32_t checked_u32(std::uint64_t v) {
    return v > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(v);
  }

  void mux_indicator(Signal* s) {
    const Token& t = peek();
    const std::string& x = t.text;
    if (x == "M") {
      s->mux_role = MuxRole::kMultiplexor;
    } else if (x.size() >= 2 && x[0] == 'm' && is_digit(static_cast<unsigned char>(x[1]))) {
      std::size_t end = 1;
      while (end < x.size() && is_digit(static_cast<unsigned char>(x[end]))) ++end;
      std::uint64_t v = 0;
      const auto r = std::from_chars(x.data() + 1, x.data() + end, v);
      if (r.ec != std::errc())
        fail(t.loc, fmt::format("multiplexer value in '{}' is too large", x));
      if (end == x.size()) {
        s->mux_role = MuxRole::kMultiplexed;
      } else if (end + 1 == x.size() && x[end] == 'M') {
        s->mux_role = MuxRole::kMultiplexedMultiplexor;
      } else {
        expected("multiplexer indicator M, m<n> or m<n>M");
      }
      s->mux_value = v;
    } else {
      expected("':' or a multiplexer indicator (M, m<n>, m<n>M)");
    }
    next();
  }

  void comment() {
    PendingComment c;
    c.ref.loc = peek().loc;
    if (peek().kind == TokenKind::kString) {
      c.ref.target = Target::kNetwork;
    } else if (peek().kind == TokenKind::kNumber) {
      warn(peek().loc, WarningKind::kSyntax,
           fmt::format("CM_ {} without BO_: taken as the comment of message {}", peek().text,
                       peek().text));
      c.ref = message_or_signal_ref(false);
    } else {
      object_ref(&c.ref, "BU_, BO_, SG_, EV_ or a string after CM_");
    }
    c.text = expect_string("the comment text (a string)");
    expect_punct(';', "at the end of CM_");
    comments_.push_back(std::move(c));
  }

  void object_ref(PendingRef* r, const char* what) {
    if (peek_ident("BU_")) {
      next();
      r->target = Target::kNode;
      r->loc = peek().loc;
      r->name = expect_ident("a node name");
    } else if (peek_ident("BO_")) {
      next();
      *r = message_or_signal_ref(false);
    } else if (peek_ident("SG_")) {
      next();
      *r = message_or_signal_ref(true);
    } else if (peek_ident("EV_")) {
      next();
      r->target = Target::kEnvVar;
      r->loc = peek().loc;
      r->name = expect_ident("an environment variable name");
    } else {
      expected(what);
    }
  }

  void attribute_definition(Location loc) {
    AttributeDefinition d;
    d.location = loc;
    if (peek().kind == TokenKind::kIdent) {
      const std::string o = peek().text;
      if (o == "BU_") {
        d.object = AttributeObject::kNode;
      } else if (o == "BO_") {
        d.object = AttributeObject::kMessage;
      } else if (o == "SG_") {
        d.object = AttributeObject::kSignal;
      } else if (o == "EV_") {
        d.object = AttributeObject::kEnvVar;
      } else {
        expected("BU_, BO_, SG_, EV_ or the attribute name (a string)");
      }
      next();
    }
    const Location name_loc = peek().loc;
    d.name = expect_string("the attribute name (a string)");
    const bool twice = db_.find_attribute_definition(d.name) != nullptr;
    const std::string type = expect_ident("the attribute type INT, HEX, FLOAT, STRING or ENUM");
    if (type == "INT" || type == "HEX" || type == "FLOAT") {
      d.type = type == "INT" ? AttributeType::kInt
                             : (type == "HEX" ? AttributeType::kHex : AttributeType::kFloat);
      d.minimum = expect_number("the attribute minimum");
      d.maximum = expect_number("the attribute maximum");
    } else if (type == "STRING") {
      d.type = AttributeType::kString;
    } else if (type == "ENUM") {
      d.type = AttributeType::kEnum;
      while (peek().kind == TokenKind::kString) {
        d.enum_values.push_back(next().text);
        if (!peek_punct(',')) break;
        next();
      }
    } else {
      fail(t_[i_ - 1].loc, fmt::format("unknown attribute type '{}' (expected INT, HEX, FLOAT, "
                                       "STRING or ENUM)",
                                       type));
    }
    expect_punct(';', "at the end of BA_DEF_");
    if (twice) {
      warn(name_loc, WarningKind::kAttribute,
           fmt::format("attribute \"{}\" is defined twice; the first definition is kept", d.name));
      return;
    }
    db_.attribute_definitions.push_back(std::move(d));
  }

  void attribute() {
    PendingAttribute a;
    a.name_loc = peek().loc;
    a.name = expect_string("the attribute name (a string) after BA_");
    a.ref.loc = peek().loc;
    if (peek().kind == TokenKind::kIdent) {
      object_ref(&a.ref, "BU_, BO_, SG_, EV_ or the attribute value");
    } else {
      a.ref.target = Target::kNetwork;
    }
    a.value_loc = peek().loc;
    a.value = expect_attribute_value();
    expect_punct(';', "at the end of BA_");
    attributes_.push_back(std::move(a));
  }

  void extended_mux() {
    PendingExtMux e;
    e.ref = message_or_signal_ref(true);
    e.multiplexor_loc = peek().loc;
    e.multiplexor = expect_ident("the multiplexor signal name");
    while (true) {
      MuxRange r;
      r.low = expect_uint("the low end of a multiplexer value range");
      expect_punct('-', "between the ends of a multiplexer value range");
      r.high = expect_uint("the high end of a multiplexer value range");
      e.ranges.push_back(r);
      if (!peek_punct(',')) break;
      next();
    }
    expect_punct(';', "at the end of SG_MUL_VAL_");
    ext_mux_.push_back(std::move(e));
  }

  // ---- resolution of references ----
  // Every failed lookup below is a warning naming what was dropped (canmatrix and cantools read
  // such files too); nullptr means "drop this item".
  Message* lookup_message(const PendingRef& r) {
    if (r.message_id > 0xFFFFFFFFULL) return nullptr;
    const auto [id, extended] = normalize_id(r.message_id);
    for (Message& m : db_.messages) {
      if (m.id == id && m.extended == extended) return &m;
    }
    return nullptr;
  }

  Message* message_of(const PendingRef& r, const char* what) {
    if (is_pseudo_id(r.message_id)) return nullptr;  // pseudo messages are dropped silently
    Message* m = lookup_message(r);
    if (m == nullptr) {
      warn(r.loc, WarningKind::kUndefinedReference,
           fmt::format("no message with ID {} (BO_); {} dropped", r.message_id, what));
    }
    return m;
  }

  Signal* signal_of(const PendingRef& r, const char* what) {
    Message* m = message_of(r, what);
    if (m == nullptr) return nullptr;
    for (Signal& s : m->signals) {
      if (s.name == r.name) return &s;
    }
    warn(r.loc, WarningKind::kUndefinedReference,
         fmt::format("message '{}' has no signal '{}'; {} dropped", m->name, r.name, what));
    return nullptr;
  }

  Node* node_of(const PendingRef& r, const char* what) {
    for (Node& n : db_.nodes) {
      if (n.name == r.name) return &n;
    }
    warn(r.loc, WarningKind::kUndefinedReference,
         fmt::format("no node '{}' in BU_; {} dropped", r.name, what));
    return nullptr;
  }

  static AttributeObject object_of(Target t) {
    switch (t) {
      case Target::kNode:
        return AttributeObject::kNode;
      case Target::kMessage:
        return AttributeObject::kMessage;
      case Target::kSignal:
        return AttributeObject::kSignal;
      case Target::kEnvVar:
        return AttributeObject::kEnvVar;
      case Target::kNetwork:
        break;
    }
    return AttributeObject::kNetwork;
  }

  bool value_fits(const AttributeDefinition& d, const AttributeValue& v, Location loc) {
    const bool wants_string = d.type == AttributeType::kString;
    const bool either = d.type == AttributeType::kEnum;  // index or the enumerator's name
    if (!either && v.is_string != wants_string) {
      warn(loc, WarningKind::kAttribute,
           fmt::format("attribute \"{}\" expects a {}; value dropped", d.name,
                       wants_string ? "string" : "number"));
      return false;
    }
    return true;
  }

  void resolve() {
    for (PendingDefault& p : defaults_) {
      auto it = std::find_if(db_.attribute_definitions.begin(), db_.attribute_definitions.end(),
                             [&](const AttributeDefinition& d) { return d.name == p.name; });
      if (it == db_.attribute_definitions.end()) {
        warn(p.name_loc, WarningKind::kAttribute,
             fmt::format("default for undefined attribute \"{}\" (no BA_DEF_); dropped", p.name));
        continue;
      }
      if (value_fits(*it, p.value, p.name_loc)) it->default_value = std::move(p.value);
    }
    for (PendingComment& c : comments_) {
      switch (c.ref.target) {
        case Target::kNetwork:
          db_.comment = std::move(c.text);
          break;
        case Target::kNode:
          if (Node* n = node_of(c.ref, "comment")) n->comment = std::move(c.text);
          break;
        case Target::kMessage:
          if (Message* m = message_of(c.ref, "comment")) m->comment = std::move(c.text);
          break;
        case Target::kSignal:
          if (Signal* s = signal_of(c.ref, "comment")) s->comment = std::move(c.text);
          break;
        case Target::kEnvVar:
          break;  // environment variables are not modelled
      }
    }
    for (PendingAttribute& a : attributes_) {
      const AttributeDefinition* d = db_.find_attribute_definition(a.name);
      if (d == nullptr) {
        warn(a.name_loc, WarningKind::kAttribute,
             fmt::format("attribute \"{}\" has no BA_DEF_; value dropped", a.name));
        continue;
      }
      if (d->object != object_of(a.ref.target)) {
        warn(a.ref.loc, WarningKind::kAttribute,
             fmt::format("attribute \"{}\" is not defined for this kind of object; value dropped",
                         a.name));
        continue;
      }
      if (!value_fits(*d, a.value, a.value_loc)) continue;
      Attributes* target = nullptr;
      switch (a.ref.target) {
        case Target::kNetwork:
          target = &db_.attributes;
          break;
        case Target::kNode:
          if (Node* n = node_of(a.ref, "attribute")) target = &n->attributes;
          break;
        case Target::kMessage:
          if (Message* m = message_of(a.ref, "attribute")) target = &m->attributes;
          break;
        case Target::kSignal:
          if (Signal* s = signal_of(a.ref, "attribute")) target = &s->attributes;
          break;
        case Target::kEnvVar:
          break;
      }
      if (target != nullptr) (*target)[a.name] = std::move(a.value);
    }
    for (PendingValues& v : values_) {
      if (Signal* s = signal_of(v.ref, "value descriptions (VAL_)")) {
        s->value_descriptions = std::move(v.values);
      }
    }
    for (PendingValType& v : valtypes_) {
      Signal* s = signal_of(v.ref, "value type (SIG_VALTYPE_)");
      if (s == nullptr) continue;
      if (v.type > 2U) {
        warn(v.type_loc, WarningKind::kSyntax,
             "expected value type 0 (integer), 1 (float) or 2 (double); SIG_VALTYPE_ dropped");
        continue;
      }
      s->value_type = v.type == 0U ? ValueType::kInteger
                                   : (v.type == 1U ? ValueType::kFloat32 : ValueType::kFloat64);
    }
    for (PendingExtMux& e : ext_mux_) {
      Signal* s = signal_of(e.ref, "multiplexer ranges (SG_MUL_VAL_)");
      if (s == nullptr) continue;
      const Message* m = message_of(e.ref, "multiplexer ranges (SG_MUL_VAL_)");
      const Signal* mux = m->find_signal(e.multiplexor);
      if (mux == nullptr) {
        warn(e.multiplexor_loc, WarningKind::kMultiplexing,
             fmt::format("message '{}' has no multiplexor signal '{}'; SG_MUL_VAL_ dropped",
                         m->name, e.multiplexor));
        continue;
      }
      if (mux->mux_role != MuxRole::kMultiplexor &&
          mux->mux_role != MuxRole::kMultiplexedMultiplexor) {
        warn(e.multiplexor_loc, WarningKind::kMultiplexing,
             fmt::format("signal '{}' is not a multiplexor (M or m<n>M); SG_MUL_VAL_ dropped",
                         e.multiplexor));
        continue;
      }
      const bool ordered = std::all_of(e.ranges.begin(), e.ranges.end(),
                                       [](const MuxRange& r) { return r.low <= r.high; });
      if (!ordered) {
        warn(e.multiplexor_loc, WarningKind::kMultiplexing,
             "multiplexer range low end above high end; SG_MUL_VAL_ dropped");
        continue;
      }
      if (!s->extended_mux) s->extended_mux = ExtendedMux{e.multiplexor, {}};
      s->extended_mux->ranges.insert(s->extended_mux->ranges.end(), e.ranges.begin(),
                                     e.ranges.end());
    }
  }

  void validate() {
    for (std::size_t i = 0; i < db_.messages.size(); ++i) {
      Message& m = db_.messages[i];
      for (std::size_t j = 0; j < i; ++j) {
        const Message& o = db_.messages[j];
        if (o.id == m.id && o.extended == m.extended) {
          fail(m.location,
               fmt::format("message ID 0x{:X} of '{}' already used by '{}'", m.id, m.name, o.name));
        }
      }
      bool has_multiplexor = false;
      for (const Signal& s : m.signals) {
        has_multiplexor = has_multiplexor || s.mux_role == MuxRole::kMultiplexor ||
                          s.mux_role == MuxRole::kMultiplexedMultiplexor;
      }
      for (std::size_t a = 0; a < m.signals.size(); ++a) {
        Signal& s = m.signals[a];
        for (std::size_t b = 0; b < a; ++b) {
          if (m.signals[b].name == s.name) {
            fail(s.location,
                 fmt::format("signal '{}' appears twice in message '{}'", s.name, m.name));
          }
        }
        if (s.length < 1U || s.length > 64U) {
          fail(s.location,
               fmt::format("signal '{}' has length {} (must be 1..64)", s.name, s.length));
        }
        const std::uint64_t bits = std::uint64_t{m.dlc} * 8U;
        const std::uint64_t lsb_end =
            s.byte_order == ByteOrder::kLittleEndian
                ? std::uint64_t{s.start_bit} + s.length
                : (std::uint64_t{s.start_bit} / 8U) * 8U + (7U - s.start_bit % 8U) + s.length;
        if (lsb_end > bits) {
          s.fits_message = false;
          warn(s.location, WarningKind::kSignalOutsideMessage,
               fmt::format("signal '{}' (start bit {}, length {}, {}) does not fit in message "
                           "'{}' (DLC {}: {} bits); kept, but it cannot be decoded",
                           s.name, s.start_bit, s.length,
                           s.byte_order == ByteOrder::kLittleEndian ? "Intel" : "Motorola", m.name,
                           m.dlc, bits));
        }
        if ((s.value_type == ValueType::kFloat32 && s.length != 32U) ||
            (s.value_type == ValueType::kFloat64 && s.length != 64U)) {
          fail(s.location, fmt::format("signal '{}' is {} but {} bits long", s.name,
                                       s.value_type == ValueType::kFloat32 ? "float (32 bits)"
                                                                           : "double (64 bits)",
                                       s.length));
        }
        if ((s.mux_role == MuxRole::kMultiplexed ||
             s.mux_role == MuxRole::kMultiplexedMultiplexor) &&
            !has_multiplexor) {
          warn(s.location, WarningKind::kMultiplexing,
               fmt::format("signal '{}' is multiplexed (m{}) but message '{}' has no "
                           "multiplexor (M); kept as written",
                           s.name, s.mux_value, m.name));
        }
      }
    }
  }

  std::vector<ParseWarning> warnings_;

  std::vector<Token> t_;
  std::size_t i_{0};
  Database db_;
  std::vector<PendingDefault> defaults_;
  std::vector<PendingComment> comments_;
  std::vector<PendingAttribute> attributes_;
  std::vector<PendingValues> values_;
  std::vector<PendingValType> valtypes_;
  std::vector<PendingExtMux> ext_mux_;
};

}  // namespace

ParseResult parse_dbc(std::string_view text) {
  ParseResult result;
  std::vector<Token> tokens;
  try {
    tokens = Lexer(text).run();
  } catch (const Failure& f) {
    result.error = f.error;
    return result;
  }
  Parser parser(std::move(tokens));
  try {
    result.database = parser.run();
  } catch (const Failure& f) {
    result.error = f.error;
  }
  result.warnings = parser.take_warnings();
  return result;
}

ParseResult parse_dbc_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {  // opens, reads as empty: "messages 0" once
    ParseResult r;
    r.error = ParseError{{0, 0}, "is a folder, not a DBC file"};
    return r;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ParseResult r;
    r.error = ParseError{{0, 0}, "cannot open file"};
    return r;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    ParseResult r;
    r.error = ParseError{{0, 0}, "read error"};
    return r;
  }
  return parse_dbc(ss.str());
}

}  // namespace sideslip::dbc
