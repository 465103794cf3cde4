// Exact text and JSON dumps of a small DBC (expected strings written by hand from the input).
#include <gtest/gtest.h>

#include <string>

#include "dbc/dbc_format.hpp"

namespace dbc = sideslip::dbc;

namespace {

const char* const kSmall = R"(VERSION "1.2"
BU_: ECU
BO_ 2147484160 Ext: 8 ECU
 SG_ Sel M : 0|4@1+ (1,0) [0|15] "" ECU
 SG_ Val m2 : 15|12@0- (0.1,-5) [-10|10] "m/s" ECU
SIG_VALTYPE_ 2147484160 Fl : 1;
BA_DEF_ BO_ "GenMsgCycleTime" INT 0 1000;
BA_ "GenMsgCycleTime" BO_ 2147484160 50;
VAL_ 2147484160 Sel 2 "Val" 0 "None" ;
CM_ SG_ 2147484160 Val "a \"quoted\"
line";
)";

TEST(DbcFormat, Text) {
  // SIG_VALTYPE_ of the unknown signal "Fl" is a warning at its line:column (references are
  // checked; canmatrix and cantools also read such files) and is dropped.
  const dbc::ParseResult bad = dbc::parse_dbc(kSmall);
  ASSERT_FALSE(bad.error.has_value());
  ASSERT_EQ(bad.warnings.size(), 1U);
  EXPECT_EQ(bad.warnings[0].kind, dbc::WarningKind::kUndefinedReference);
  EXPECT_EQ(bad.warnings[0].location.line, 6U);
  EXPECT_EQ(bad.warnings[0].location.column, 25U);

  std::string text = kSmall;
  text.replace(text.find("SIG_VALTYPE_"), text.find("BA_DEF_") - text.find("SIG_VALTYPE_"), "");
  const dbc::ParseResult r = dbc::parse_dbc(text);
  ASSERT_FALSE(r.error.has_value()) << r.error->message;
  EXPECT_EQ(dbc::format_text(*r.database),
            "version \"1.2\"\n"
            "nodes ECU\n"
            "messages 1\n"
            "\n"
            "0x00000200 Ext extended dlc=8 cycle_time_ms=50 transmitter=ECU signals=2\n"
            "  attributes GenMsgCycleTime=50\n"
            "  Sel start_bit=0 length=4 intel unsigned integer factor=1 offset=0 range=[0, 15] "
            "unit=\"\" receivers=ECU\n"
            "    mux multiplexor\n"
            "    values 2=\"Val\" 0=\"None\"\n"
            "  Val start_bit=15 length=12 motorola signed integer factor=0.1 offset=-5 "
            "range=[-10, 10] unit=\"m/s\" receivers=ECU\n"
            "    mux multiplexed value=2\n");
  EXPECT_EQ(dbc::format_json(*r.database),
            "{\"version\":\"1.2\",\"nodes\":[\"ECU\"],\"value_tables\":[],\"attributes\":{},"
            "\"comment\":\"\",\"messages\":[{\"id\":512,\"extended\":true,\"name\":\"Ext\","
            "\"dlc\":8,\"cycle_time_ms\":50,\"transmitter\":\"ECU\",\"comment\":\"\","
            "\"attributes\":{\"GenMsgCycleTime\":50},\"signals\":["
            "{\"name\":\"Sel\",\"start_bit\":0,\"length\":4,\"byte_order\":\"intel\","
            "\"signed\":false,\"value_type\":\"integer\",\"factor\":1,\"offset\":0,"
            "\"minimum\":0,\"maximum\":15,\"unit\":\"\",\"receivers\":[\"ECU\"],"
            "\"multiplexing\":{\"role\":\"multiplexor\",\"value\":null,\"extended\":null},"
            "\"values\":[{\"value\":2,\"description\":\"Val\"},{\"value\":0,\"description\":"
            "\"None\"}],\"comment\":\"\",\"attributes\":{}},"
            "{\"name\":\"Val\",\"start_bit\":15,\"length\":12,\"byte_order\":\"motorola\","
            "\"signed\":true,\"value_type\":\"integer\",\"factor\":0.1,\"offset\":-5,"
            "\"minimum\":-10,\"maximum\":10,\"unit\":\"m/s\",\"receivers\":[\"ECU\"],"
            "\"multiplexing\":{\"role\":\"multiplexed\",\"value\":2,\"extended\":null},"
            "\"values\":[],\"comment\":\"a "
            "\\\"quoted\\\"\\nline\",\"attributes\":{}}]}],\"warnings\":[]}\n");
}

TEST(DbcFormat, JsonStringEscapesAndRepairsEncoding) {
  EXPECT_EQ(dbc::json_string("a\"b\\c\n\t\x01"), "\"a\\\"b\\\\c\\n\\t\\u0001\"");
  EXPECT_EQ(dbc::json_string("\xC3\xA4"), "\"\xC3\xA4\"");                   // valid UTF-8 kept
  EXPECT_EQ(dbc::json_string("\xE4rger"), "\"\\u00e4rger\"");                // Latin-1 byte
  EXPECT_EQ(dbc::json_string("\xC0\xAF"), "\"\\u00c0\\u00af\"");             // overlong: not UTF-8
  EXPECT_EQ(dbc::json_string("\xED\xA0\x80"), "\"\\u00ed\\u00a0\\u0080\"");  // surrogate
  EXPECT_EQ(dbc::json_string("\xF0\x9F\x9A\x97"), "\"\xF0\x9F\x9A\x97\"");
  EXPECT_EQ(dbc::json_string("\xF0\x9F"), "\"\\u00f0\\u009f\"");  // truncated sequence
}

}  // namespace
