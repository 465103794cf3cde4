// DBC parser on hand-written hard cases and on malformed files (each with its line:column).
#include <gtest/gtest.h>

#include <string>

#include "dbc/dbc_parser.hpp"

namespace dbc = sideslip::dbc;

namespace {

dbc::Database parse_ok(const std::string& text) {
  dbc::ParseResult r = dbc::parse_dbc(text);
  if (r.error) {
    ADD_FAILURE() << r.error->location.line << ":" << r.error->location.column << ": "
                  << r.error->message;
    return {};
  }
  return *r.database;
}

const char* const kMux = R"(VERSION "mux test"

NS_ :
	NS_DESC_
	CM_
	BA_DEF_
	BU_SG_REL_

BS_:

BU_: Gateway Body
VAL_TABLE_ Gear 3 "Reverse" 2 "Drive" 1 "Neutral" 0 "Park" ;

BO_ 100 MuxMsg: 8 Gateway
 SG_ Selector M : 0|8@1+ (1,0) [0|255] "" Body
 SG_ Temp m0 : 8|16@1- (0.5,-40) [-100|215.5] "degC" Body,Gateway
 SG_ Pressure m1 : 15|12@0+ (-0.25,1E-005) [-1023.75|0] "kPa" Body
 SG_ Always : 56|8@1+ (1,0) [0|0] "" Vector__XXX

BO_ 2566853172 ExtMux: 64 Body
 SG_ Mux1 M : 0|8@1+ (1,0) [0|0] "" Gateway
 SG_ Mux2 m1M : 8|8@1+ (1,0) [0|0] "" Gateway
 SG_ Deep m2 : 16|8@1+ (1,0) [0|0] "" Gateway
 SG_ F32 m3 : 32|32@1- (1,0) [0|0] "" Gateway
 SG_ F64 m4 : 64|64@1- (1,0) [0|0] "" Gateway

BO_ 5 Empty: 0 Vector__XXX

BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX
 SG_ Orphan : 0|8@1+ (1,0) [0|0] "" Vector__XXX

EV_ EnvTest: 0 [0|100] "" 0 1 DUMMY_NODE_VECTOR0 Vector__XXX;
BO_TX_BU_ 100 : Gateway,Body;
SGTYPE_ T1 : 8@1+ (1,0) [0|0] "" 0 , Gear;
SIG_GROUP_ 100 Grp 1 : Selector Temp;
CM_ "Network
comment with \"quotes\"";
CM_ BU_ Body "Body controller";
CM_ BO_ 100 "Multiplexed message";
CM_ SG_ 100 Temp "Coolant temperature";
CM_ EV_ EnvTest "ignored";
BA_DEF_ BO_  "GenMsgCycleTime" INT 0 65535;
BA_DEF_ SG_  "SigFloat" FLOAT -1.5 1.5;
BA_DEF_  "BusType" STRING ;
BA_DEF_ BU_  "NodeKind" ENUM  "A","B";
BA_DEF_ BO_  "Hex" HEX 0 4095;
BA_DEF_REL_ BU_SG_REL_ "RelAttr" INT 0 1;
BA_DEF_DEF_  "GenMsgCycleTime" 100;
BA_DEF_DEF_  "BusType" "CAN FD";
BA_DEF_DEF_REL_ "RelAttr" 0;
BA_ "BusType" "CAN";
BA_ "GenMsgCycleTime" BO_ 2566853172 20;
BA_ "SigFloat" SG_ 100 Temp -0.25;
BA_ "NodeKind" BU_ Body 1;
BA_ "Hex" BO_ 100 0x1F;
BA_ "GenMsgCycleTime" BO_ 3221225472 5;
BA_REL_ "RelAttr" BU_SG_REL_ Body SG_ 100 Temp 1;
VAL_ 100 Selector 1 "Pressure" 0 "Temperature" ;
VAL_ 100 Temp -80 "Invalid" ;
VAL_ EnvTest 0 "Off" ;
SIG_VALTYPE_ 2566853172 F32 : 1;
SIG_VALTYPE_ 2566853172 F64 : 2;
SG_MUL_VAL_ 2566853172 Mux2 Mux1 1-1;
SG_MUL_VAL_ 2566853172 Deep Mux2 2-2, 4-10;
BU_SG_REL_ Body SG_ 100 Temp;
)";

TEST(DbcParser, MultiplexingAttributesAndSkippedSections) {
  const dbc::Database db = parse_ok(kMux);
  EXPECT_EQ(db.version, "mux test");
  ASSERT_EQ(db.nodes.size(), 2U);
  EXPECT_EQ(db.nodes[1].name, "Body");
  EXPECT_EQ(db.nodes[1].comment, "Body controller");
  ASSERT_EQ(db.value_tables.size(), 1U);
  EXPECT_EQ(db.value_tables[0].values[0].value, 3);
  EXPECT_EQ(db.value_tables[0].values[0].description, "Reverse");
  EXPECT_EQ(db.comment, "Network\ncomment with \"quotes\"");
  ASSERT_EQ(db.messages.size(), 3U);  // pseudo message dropped

  const dbc::Message& m = db.messages[0];
  EXPECT_EQ(m.id, 100U);
  EXPECT_FALSE(m.extended);
  EXPECT_EQ(m.dlc, 8U);
  EXPECT_EQ(m.transmitter, "Gateway");
  EXPECT_EQ(m.comment, "Multiplexed message");
  ASSERT_EQ(m.signals.size(), 4U);
  EXPECT_EQ(m.signals[0].mux_role, dbc::MuxRole::kMultiplexor);
  ASSERT_EQ(m.signals[0].value_descriptions.size(), 2U);
  EXPECT_EQ(m.signals[0].value_descriptions[0].description, "Pressure");
  const dbc::Signal& temp = m.signals[1];
  EXPECT_EQ(temp.mux_role, dbc::MuxRole::kMultiplexed);
  EXPECT_EQ(temp.mux_value, 0U);
  EXPECT_EQ(temp.start_bit, 8U);
  EXPECT_EQ(temp.length, 16U);
  EXPECT_TRUE(temp.is_signed);
  EXPECT_EQ(temp.factor, 0.5);
  EXPECT_EQ(temp.offset, -40.0);
  EXPECT_EQ(temp.minimum, -100.0);
  EXPECT_EQ(temp.maximum, 215.5);
  EXPECT_EQ(temp.unit, "degC");
  ASSERT_EQ(temp.receivers.size(), 2U);
  EXPECT_EQ(temp.receivers[1], "Gateway");
  EXPECT_EQ(temp.comment, "Coolant temperature");
  EXPECT_EQ(temp.value_descriptions[0].value, -80);
  EXPECT_EQ(temp.attributes.at("SigFloat").number, -0.25);
  const dbc::Signal& p = m.signals[2];
  EXPECT_EQ(p.mux_value, 1U);
  EXPECT_EQ(p.byte_order, dbc::ByteOrder::kBigEndian);
  EXPECT_FALSE(p.is_signed);
  EXPECT_EQ(p.factor, -0.25);
  EXPECT_EQ(p.offset, 1e-5);
  EXPECT_EQ(m.signals[3].mux_role, dbc::MuxRole::kNone);
  EXPECT_EQ(m.attributes.at("Hex").number, 31.0);
  EXPECT_EQ(db.message_number(m, "GenMsgCycleTime", -1), 100.0);  // BA_DEF_DEF_ default

  const dbc::Message& x = db.messages[1];
  EXPECT_TRUE(x.extended);
  EXPECT_EQ(x.id, 0x18FF1234U);
  EXPECT_EQ(x.dlc, 64U);
  EXPECT_EQ(db.message_number(x, "GenMsgCycleTime", -1), 20.0);
  EXPECT_EQ(x.signals[1].mux_role, dbc::MuxRole::kMultiplexedMultiplexor);
  EXPECT_EQ(x.signals[1].mux_value, 1U);
  ASSERT_TRUE(x.signals[1].extended_mux.has_value());
  EXPECT_EQ(x.signals[1].extended_mux->multiplexor, "Mux1");
  const dbc::Signal& deep = x.signals[2];
  ASSERT_TRUE(deep.extended_mux.has_value());
  EXPECT_EQ(deep.extended_mux->multiplexor, "Mux2");
  ASSERT_EQ(deep.extended_mux->ranges.size(), 2U);
  EXPECT_EQ(deep.extended_mux->ranges[1].low, 4U);
  EXPECT_EQ(deep.extended_mux->ranges[1].high, 10U);
  EXPECT_EQ(x.signals[3].value_type, dbc::ValueType::kFloat32);
  EXPECT_EQ(x.signals[4].value_type, dbc::ValueType::kFloat64);
  EXPECT_EQ(x.signals[0].value_type, dbc::ValueType::kInteger);

  EXPECT_EQ(db.messages[2].name, "Empty");
  EXPECT_EQ(db.messages[2].dlc, 0U);
  EXPECT_TRUE(db.messages[2].signals.empty());

  EXPECT_EQ(db.attributes.at("BusType").text, "CAN");
  EXPECT_EQ(db.nodes[1].attributes.at("NodeKind").number, 1.0);
  const dbc::AttributeDefinition* kind = db.find_attribute_definition("NodeKind");
  ASSERT_NE(kind, nullptr);
  EXPECT_EQ(kind->type, dbc::AttributeType::kEnum);
  ASSERT_EQ(kind->enum_values.size(), 2U);
  EXPECT_EQ(kind->enum_values[1], "B");
  EXPECT_EQ(db.find_attribute_definition("RelAttr"), nullptr);  // BA_DEF_REL_ skipped
}

std::string to_crlf(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '\n') out += '\r';
    out += c;
  }
  return out;
}

TEST(DbcParser, CrlfAndBomGiveTheSameModel) {
  const dbc::Database lf = parse_ok(kMux);
  const dbc::Database crlf = parse_ok("\xEF\xBB\xBF" + to_crlf(kMux));
  ASSERT_EQ(crlf.messages.size(), lf.messages.size());
  EXPECT_EQ(crlf.version, lf.version);
  EXPECT_EQ(crlf.comment, lf.comment);  // CRLF inside strings becomes LF
  for (std::size_t i = 0; i < lf.messages.size(); ++i) {
    ASSERT_EQ(crlf.messages[i].signals.size(), lf.messages[i].signals.size());
    for (std::size_t j = 0; j < lf.messages[i].signals.size(); ++j) {
      const dbc::Signal& a = lf.messages[i].signals[j];
      const dbc::Signal& b = crlf.messages[i].signals[j];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.location.line, b.location.line);
      EXPECT_EQ(a.location.column, b.location.column);
      EXPECT_EQ(a.factor, b.factor);
    }
  }
  EXPECT_EQ(lf.messages[0].signals[1].location.line, 16U);
  EXPECT_EQ(lf.messages[0].signals[1].location.column, 2U);
}

TEST(DbcParser, RealWorldLeniency) {
  // opendbc-style 29-bit ID without bit 31, receivers omitted, references by the same ID.
  const dbc::Database db = parse_ok(
      "BO_ 506855454 CAM: 1 CAMERA\n SG_ S : 7|8@0+ (1,0) [0|0] \"\"\n"
      "BO_ 2566853172 EXT: 1 CAMERA\n SG_ T : 0|8@1+ (1,0) [0|0] \"\"\n"
      "CM_ BO_ 506855454 \"cam\";\nCM_ SG_ 2566853172 T \"t\";\n");
  ASSERT_EQ(db.messages.size(), 2U);
  EXPECT_TRUE(db.messages[0].extended);
  EXPECT_EQ(db.messages[0].id, 506855454U);
  EXPECT_EQ(db.messages[0].comment, "cam");
  EXPECT_TRUE(db.messages[0].signals[0].receivers.empty());
  EXPECT_TRUE(db.messages[1].extended);
  EXPECT_EQ(db.messages[1].id, 0x18FF1234U);
  EXPECT_EQ(db.messages[1].signals[0].comment, "t");
  EXPECT_NE(db.find_message(0x18FF1234U, true), nullptr);
  EXPECT_EQ(db.find_message(0x18FF1234U, false), nullptr);
}

TEST(DbcParser, EmptyAndMinimalInputs) {
  EXPECT_TRUE(parse_ok("").messages.empty());
  EXPECT_TRUE(parse_ok("\xEF\xBB\xBF").messages.empty());
  EXPECT_TRUE(parse_ok("VERSION \"\"\r\n\r\nNS_ :\r\n\r\nBS_:\r\n\r\nBU_:\r\n").nodes.empty());
  // Receivers separated by blanks (seen in some generated files), BS_ with a baud rate.
  const dbc::Database db =
      parse_ok("BS_: 500 : 12,34\nBU_: A B\nBO_ 1 M: 1 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A B\n");
  ASSERT_EQ(db.messages.size(), 1U);
  EXPECT_EQ(db.messages[0].signals[0].receivers.size(), 2U);
}

struct Bad {
  const char* text;
  std::uint32_t line;
  std::uint32_t column;
  const char* message_part;
};

// Each malformed file and the exact position the error must name.
const Bad kBad[] = {
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@2+ (1,0) [0|0] \"\" A\n", 2, 14,
     "expected byte order 0 (Motorola) or 1 (Intel) after '@', got number 2"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1* (1,0) [0|0] \"\" A\n", 2, 15, "expected '+' (unsigned)"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1;0) [0|0] \"\" A\n", 2, 19,
     "expected ',' between factor and offset, got ';'"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] A\n", 2, 29, "expected the unit"},
    {"BO_ 1 M: 8 A\n SG_ S mX : 0|8@1+ (1,0) [0|0] \"\" A\n", 2, 8, "multiplexer indicator"},
    {"BO_ 1 M: 8 A\n SG_ S m1x : 0|8@1+ (1,0) [0|0] \"\" A\n", 2, 8, "m<n>M"},
    {"BO_ 1 M 8 A\n", 1, 9, "expected ':' after the message name, got number 8"},
    {"\xEF\xBB\xBFVERSION \"\"\r\nBO_ 1 M 8 A\r\n", 2, 9, "expected ':' after the message name"},
    {"VERSION \"abc\n\n", 1, 9, "unterminated string"},
    {"SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n", 1, 1, "SG_ outside a message"},
    {"$$$", 1, 1, "expected a keyword"},
    {"BO_ 4294967296 M: 8 A\n", 1, 5, "message ID 4294967296 exceeds 32 bits"},
    {"BO_ 536870912 M: 8 A\n", 1, 5, "extended message ID 0x20000000 exceeds 29 bits"},
    {"BO_ 99999999999999999999 M: 8 A\n", 1, 5, "expected the message ID after BO_"},
    {"BO_ 1 M: 65 A\n", 1, 10, "DLC 65 exceeds 64 bytes"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|0@1+ (1,0) [0|0] \"\" A\n", 2, 2, "length 0 (must be 1..64)"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|65@1+ (1,0) [0|0] \"\" A\n", 2, 2, "length 65"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1e999,0) [0|0] \"\" A\n", 2, 18, "not a finite number"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|16@1+ (1,0) [0|0] \"\" A\nSIG_VALTYPE_ 1 S : 1;\n", 2, 2,
     "is float (32 bits) but 16 bits long"},
    {"BO_ 1 M: 8 A\nBO_ 1 N: 8 A\n", 2, 1, "message ID 0x1 of 'N' already used by 'M'"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n SG_ S : 8|8@1+ (1,0) [0|0] \"\" A\n", 3, 2,
     "signal 'S' appears twice"},
    {"BA_DEF_ BO_ \"X\" INT 0 10\nBA_ \"X\" BO_ 1 3;\n", 2, 1,
     "expected ';' at the end of BA_DEF_, got 'BA_'"},
    {"BA_DEF_ BO_ \"X\" LONG 0 10;\n", 1, 17, "unknown attribute type 'LONG'"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\nVAL_ 1 S 0 \"x\" 1 ;\n", 3, 18,
     "expected the value's description"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\nVAL_ 1 S 0.5 \"x\" ;\n", 3, 10,
     "expected an integer value"},
    {"CM_ XX_ 1 \"x\";\n", 1, 5, "expected BU_, BO_, SG_, EV_ or a string after CM_"},
    {"BO_ 1 M: 8 A\n SG_ S M : 0|8@1+ (1,0) [0|0] \"\" A\n SG_ T : 8|8@1+ (1,0) [0|0] \"\" A\n"
     "SG_MUL_VAL_ 1 T S 1 1;\n",
     4, 21, "expected '-' between the ends"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" ,\n", 2, 32, "expected a receiving node"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A,\n", 3, 1,
     "expected a receiving node after ','"},
};

// What canmatrix/cantools read and merely warn about: read, with a warning at line:column.
const Bad kWarn[] = {
    {"BO_ 1 M: 2 A\n SG_ S : 3|13@0+ (1,0) [0|0] \"\" A\n", 2, 2,
     "signal 'S' (start bit 3, length 13, Motorola) does not fit in message 'M' (DLC 2: 16 bits)"},
    {"BO_ 1 M: 0 A\n SG_ S : 0|1@1+ (1,0) [0|0] \"\" A\n", 2, 2, "does not fit"},
    {"BO_ 1 M: 8 A\n SG_ S m0 : 0|8@1+ (1,0) [0|0] \"\" A\n", 2, 2, "has no multiplexor"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|32@1+ (1,0) [0|0] \"\" A\nSIG_VALTYPE_ 1 S : 3;\n", 3, 20,
     "value type"},
    {"BO_ 1 M: 8 A\nBA_ \"Nope\" BO_ 1 3;\n", 2, 5, "attribute \"Nope\" has no BA_DEF_"},
    {"BO_ 1 M: 8 A\nBA_DEF_ BO_ \"X\" INT 0 10;\nBA_ \"X\" BO_ 1 \"three\";\n", 3, 15,
     "attribute \"X\" expects a number"},
    {"BO_ 1 M: 8 A\nBA_DEF_ SG_ \"X\" INT 0 10;\nBA_ \"X\" BO_ 1 3;\n", 3, 13,
     "not defined for this kind of object"},
    {"BO_ 1 M: 8 A\nBA_DEF_ BO_ \"X\" INT 0 10;\nBA_ \"X\" BO_ 2 3;\n", 3, 13,
     "no message with ID 2"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\nVAL_ 1 T 0 \"x\" ;\n", 3, 8,
     "message 'M' has no signal 'T'"},
    {"CM_ BU_ Nobody \"x\";\n", 1, 9, "no node 'Nobody'"},
    {"BA_DEF_DEF_ \"Undefined\" 1;\n", 1, 13, "default for undefined attribute"},
    {"BA_DEF_ \"A\" INT 0 1;\nBA_DEF_ \"A\" INT 0 1;\n", 2, 9, "defined twice"},
    {"BO_ 1 M: 8 A\n SG_ S M : 0|8@1+ (1,0) [0|0] \"\" A\n SG_ T : 8|8@1+ (1,0) [0|0] \"\" A\n"
     "SG_MUL_VAL_ 1 T S 3-1;\n",
     4, 17, "low end above high end"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n SG_ T : 8|8@1+ (1,0) [0|0] \"\" A\n"
     "SG_MUL_VAL_ 1 T S 1-1;\n",
     4, 17, "signal 'S' is not a multiplexor"},
    {"BO_ 3221225473 M: 8 A\n", 1, 5, "flag bit 30 set (a pseudo message"},
    {"BO_ 2047 M: 8 A\nBO_ 2048 N: 8 A\n", 2, 5,
     "'N' ID 0x800 is above 0x7FF without the extended flag (bit 31); taken as a 29-bit ID"},
    {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\nVAL_ 1 S 0 \"x\"", 3, 15, "missing ';'"},
    {"BO_ 1 M: 8 7\n", 1, 12, "transmitter of message 'M' is the number 7"},
    {"CM_ 1 \"x\";\n", 1, 5, "CM_ 1 without BO_"},
    {"NEW_THING_ a b c;\n", 1, 1, "unknown keyword 'NEW_THING_'"},
    {"CM_ SG_ 5 S \"x\";\n", 1, 11, "no message with ID 5 (BO_); comment dropped"},
    {"SIG_VALTYPE_ 5 S : 1;\n", 1, 16, "no message with ID 5"},
};

TEST(DbcParser, ToleratedProblemsAreWarningsWithLineAndColumn) {
  for (const Bad& b : kWarn) {
    const dbc::ParseResult r = dbc::parse_dbc(b.text);
    ASSERT_FALSE(r.error.has_value()) << b.text << "\n" << r.error->message;
    ASSERT_FALSE(r.warnings.empty()) << b.text;
    const dbc::ParseWarning& w = r.warnings.front();
    EXPECT_EQ(w.location.line, b.line) << b.text << "\n" << w.message;
    EXPECT_EQ(w.location.column, b.column) << b.text << "\n" << w.message;
    EXPECT_NE(w.message.find(b.message_part), std::string::npos)
        << b.text << "\n got: " << w.message;
  }
}

TEST(DbcParser, SignalOutsideItsMessageIsKeptAndMarked) {
  const dbc::ParseResult r = dbc::parse_dbc("BO_ 1 M: 2 A\n SG_ S : 3|13@0+ (1,0) [0|0] \"\" A\n");
  ASSERT_TRUE(r.database.has_value());
  EXPECT_FALSE(r.database->messages[0].signals[0].fits_message);
  ASSERT_EQ(r.warnings.size(), 1U);
  EXPECT_EQ(r.warnings[0].kind, dbc::WarningKind::kSignalOutsideMessage);
  EXPECT_EQ(dbc::format_warning("x.dbc", r.warnings[0]).rfind("x.dbc:2:2: warning: signal 'S'", 0),
            0U);
}

TEST(DbcParser, DoubledQuotesInsideStringsAreOneQuote) {
  const dbc::Database db = parse_ok(
      "BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|0] \"\" A\n"
      "CM_ SG_ 1 S \"say \"\"quoted\"\" here\";\nCM_ BO_ 1 \"\"\"x\"\"\";\n");
  EXPECT_EQ(db.messages[0].signals[0].comment, "say \"quoted\" here");
  EXPECT_EQ(db.messages[0].signals[0].unit, "");
  EXPECT_EQ(db.messages[0].comment, "\"x\"");
}

TEST(DbcParser, IndependentSignalPseudoMessageIsDroppedSilently) {
  const dbc::ParseResult r = dbc::parse_dbc(
      "BO_ 3221225472 VECTOR__INDEPENDENT_SIG_MSG: 0 Vector__XXX\n"
      " SG_ Lone : 0|8@1+ (1,0) [0|0] \"\" A\nCM_ SG_ 3221225472 Lone \"x\";\n");
  ASSERT_TRUE(r.database.has_value());
  EXPECT_TRUE(r.database->messages.empty());
  EXPECT_TRUE(r.warnings.empty());
}

TEST(DbcParser, MalformedFilesNameLineAndColumn) {
  for (const Bad& b : kBad) {
    const dbc::ParseResult r = dbc::parse_dbc(b.text);
    ASSERT_TRUE(r.error.has_value()) << b.text;
    EXPECT_FALSE(r.database.has_value());
    EXPECT_EQ(r.error->location.line, b.line) << b.text << "\n" << r.error->message;
    EXPECT_EQ(r.error->location.column, b.column) << b.text << "\n" << r.error->message;
    EXPECT_NE(r.error->message.find(b.message_part), std::string::npos)
        << b.text << "\n got: " << r.error->message;
  }
}

TEST(DbcParser, ErrorFormatIsCompilerStyle) {
  const dbc::ParseResult r = dbc::parse_dbc("BO_ 1 M 8 A\n");
  ASSERT_TRUE(r.error.has_value());
  EXPECT_EQ(dbc::format_error("x.dbc", *r.error),
            "x.dbc:1:9: expected ':' after the message name, got number 8");
}

TEST(DbcParser, ProjectDbcParses) {
  const dbc::ParseResult r =
      dbc::parse_dbc_file(std::string(SIDESLIP_SOURCE_DIR) + "/dbc/sideslip.dbc");
  ASSERT_FALSE(r.error.has_value()) << r.error->message;
  ASSERT_EQ(r.database->messages.size(), 5U);
}

}  // namespace
