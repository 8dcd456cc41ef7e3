// The RTC3D parameters XML (generated and read back; the shape of ematoblender's skeleton with
// its comments and stray text; entities; malformed input) and the command strings.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "protocol/device/rtc3d_command.hpp"
#include "protocol/device/rtc3d_parameters.hpp"
#include "protocol/device/rtc3d_xml.hpp"
#include "protocol/format_error.hpp"

namespace emalive::protocol::rtc3d {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

TEST(Rtc3dParameters, GeneratedXmlReadsBackToLabelsFrequencyAndPort) {
  Parameters p;
  p.server_name = "Wave & co <test>";
  p.server_version = "1.0";
  p.port = 3030;
  p.frequency_hz = 400;
  p.tool_labels = {"REF", "TT \"tip\"", "T'B", ""};
  const std::string xml = makeParametersXml(p);
  EXPECT_THAT(xml, HasSubstr("<RT_Parameters Ver='1.00'>"));
  EXPECT_THAT(xml, HasSubstr("<Frequency>400.00</Frequency>"));
  EXPECT_THAT(xml, HasSubstr("<Tool id=\"2\"><Label>TT &quot;tip&quot;</Label></Tool>"));
  const Parameters back = parseParametersXml(xml);
  EXPECT_EQ(back.server_name, p.server_name);
  EXPECT_EQ(back.port, 3030);
  ASSERT_TRUE(back.frequency_hz);
  EXPECT_DOUBLE_EQ(*back.frequency_hz, 400);
  EXPECT_EQ(back.tool_labels, p.tool_labels);
  EXPECT_THAT(back.tool_ids, ElementsAre("1", "2", "3", "4"));
}

TEST(Rtc3dParameters, ReadsTheSkeletonShapeWithCommentsStrayTextAndOddCase) {
  // As ematoblender's parameter_skeleton.xml is laid out: a prolog, '#' notes as text, spaces
  // around '=', single quotes, commented-out sections, an element name in another case.
  const std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<RT_Parameters Ver='1.00'>\n"
      "  <General> # only General used\n"
      "    <Server><Name>StaticData</Name> <Ver>1.02.03</Ver><IPadd></IPadd>\n"
      "      <Port>3030</Port> # from properties\n"
      "      <Stats><FramesSent>0</FramesSent></Stats></Server>\n"
      "  </General>\n"
      "  <The_3D><Frequency>60.00</Frequency><Unit>mm</Unit>\n"
      "    <Markers><Marker id = '100'><Label>marker 1</Label></Marker></Markers></The_3D>\n"
      "  <the_6d>\n"
      "    <Frequency> 100 </Frequency> # sampling\n"
      "    <Tools>\n"
      "      <Tool id='1'><Label> Tongue tip </Label><Description> </Description>\n"
      "        <Markers><Marker id='12'> </Marker></Markers></Tool>\n"
      "      <Tool id = \"7\"><Label><![CDATA[Jaw & <chin>]]></Label></Tool>\n"
      "      <Tool id='9'/>\n"
      "    </Tools>\n"
      "  </the_6d>\n"
      "  <!--<Force></Force>--> # not supported\n"
      "</RT_Parameters>\n";
  const Parameters p = parseParametersXml(xml);
  EXPECT_EQ(p.server_name, "StaticData");
  EXPECT_EQ(p.server_version, "1.02.03");
  EXPECT_EQ(p.port, 3030);  // from General/Server
  ASSERT_TRUE(p.frequency_hz);
  EXPECT_DOUBLE_EQ(*p.frequency_hz, 100);
  EXPECT_THAT(p.tool_labels, ElementsAre("Tongue tip", "Jaw & <chin>", ""));
  EXPECT_THAT(p.tool_ids, ElementsAre("1", "7", "9"));
}

TEST(Rtc3dParameters, AnEmptyOrNonNumericFrequencyIsAbsent) {
  EXPECT_FALSE(parseParametersXml("<RT_Parameters><The_6D><Frequency/></The_6D></RT_Parameters>").frequency_hz);
  EXPECT_FALSE(parseParametersXml("<RT_Parameters><The_6D><Frequency>fast</Frequency></The_6D></RT_Parameters>").frequency_hz);
  EXPECT_FALSE(parseParametersXml("<RT_Parameters><The_6D><Frequency>-5</Frequency></The_6D></RT_Parameters>").frequency_hz);
  EXPECT_TRUE(parseParametersXml("<RT_Parameters/>").tool_labels.empty());
}

TEST(Rtc3dParameters, EntitiesAndCharacterReferencesAreDecoded) {
  const XmlElement e = parseXml("<a x=\"&lt;&#65;&#x42;&apos;\">&amp;&gt;&quot;&#xE9;&#x1F600;</a>");
  EXPECT_EQ(*e.attribute("X"), "<AB'");
  EXPECT_EQ(e.text, "&>\"\xC3\xA9\xF0\x9F\x98\x80");
}

TEST(Rtc3dParameters, MalformedInputIsAnErrorNamingTheOffset) {
  struct Case {
    const char* xml;
    std::uint64_t offset;
    const char* expected;
  };
  const Case cases[] = {
      {"<RT_Parameters><General></RT_Parameters>", 24, "</General>"},
      {"<RT_Parameters>", 15, "</RT_Parameters>"},
      {"<a>&nbsp;</a>", 3, "a known entity"},
      {"<a>&#0;</a>", 3, "Unicode character"},
      {"<a>& b</a>", 3, "';'"},
      {"<a x=1/>", 5, "quoted value"},
      {"<a x='1' x='2'/>", 14, "each attribute once"},
      {"<a x='1'y='2'/>", 8, "a space"},
      {"<a/><b/>", 4, "one root element"},
      {"text<a/>", 0, "the root element"},
      {"<a><!-- unterminated </a>", 3, "'-->'"},
      {"", 0, "a root element"},
      {"<1a/>", 1, "an element name"},
      {"</a>", 0, "no end tag"},
      {"<a x='<'/>", 6, "no '<'"},
  };
  for (const Case& c : cases) {
    try {
      parseXml(c.xml);
      ADD_FAILURE() << "no error for " << c.xml;
    } catch (const FormatError& e) {
      EXPECT_EQ(e.offset(), std::optional<std::uint64_t>(c.offset)) << c.xml << ": " << e.what();
      EXPECT_THAT(e.expected(), HasSubstr(c.expected)) << c.xml;
    }
  }
  EXPECT_THROW(parseParametersXml("<Parameters/>"), FormatError);  // the wrong root
}

TEST(Rtc3dParameters, DeepNestingIsAnErrorNotAStackOverflow) {
  std::string deep;
  for (int i = 0; i < 10000; ++i) deep += "<a>";
  try {
    parseXml(deep);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_THAT(e.expected(), HasSubstr("nested at most 64"));
  }
}

TEST(Rtc3dCommand, CommandsSplitAtSpacesWithACaseInsensitiveName) {
  const Command c = parseCommand("  StreamFrames   FrequencyDivisor:4 6d\0");
  EXPECT_EQ(c.name, "streamframes");
  EXPECT_THAT(c.args, ElementsAre("FrequencyDivisor:4", "6d"));
  EXPECT_TRUE(parseCommand("").name.empty());
  EXPECT_EQ(parseByteOrder(parseCommand("SetByteOrder littleendian")), std::optional<ByteOrder>(ByteOrder::LittleEndian));
  EXPECT_FALSE(parseByteOrder(parseCommand("SetByteOrder Middle")));
}

TEST(Rtc3dCommand, StreamFramesRequestsAreParsedAndMalformedOnesExplained) {
  StreamRequest r = parseStreamFrames(parseCommand("StreamFrames AllFrames"));
  EXPECT_TRUE(r.error.empty());
  EXPECT_EQ(r.mode, StreamMode::AllFrames);
  EXPECT_TRUE(r.wants_6d);  // no component named: all of them
  r = parseStreamFrames(parseCommand("streamframes frequency:20 3D Analog"));
  EXPECT_EQ(r.mode, StreamMode::Frequency);
  EXPECT_EQ(r.value, 20);
  EXPECT_FALSE(r.wants_6d);
  r = parseStreamFrames(parseCommand("StreamFrames FrequencyDivisor:4 All"));
  EXPECT_EQ(r.mode, StreamMode::FrequencyDivisor);
  EXPECT_EQ(r.value, 4);
  EXPECT_TRUE(r.wants_6d);
  EXPECT_EQ(parseStreamFrames(parseCommand("StreamFrames Stop")).mode, StreamMode::Stop);
  EXPECT_THAT(parseStreamFrames(parseCommand("StreamFrames")).error, HasSubstr("no frame selection"));
  EXPECT_THAT(parseStreamFrames(parseCommand("StreamFrames FrequencyDivisor:2.5")).error, HasSubstr("whole n"));
  EXPECT_THAT(parseStreamFrames(parseCommand("StreamFrames Frequency:x")).error, HasSubstr("number n > 0"));
  EXPECT_THAT(parseStreamFrames(parseCommand("StreamFrames AllFrames 7D")).error, HasSubstr("'7D'"));
  EXPECT_EQ(streamFramesCommand(0), "StreamFrames AllFrames 6D");
  EXPECT_EQ(streamFramesCommand(100), "StreamFrames Frequency:100 6D");
  EXPECT_EQ(streamFramesCommand(12.5), "StreamFrames Frequency:12.5 6D");
  EXPECT_EQ(setByteOrderCommand(ByteOrder::BigEndian), "SetByteOrder BigEndian");
}

}  // namespace
}  // namespace emalive::protocol::rtc3d
