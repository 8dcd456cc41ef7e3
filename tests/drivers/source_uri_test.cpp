// The source URI contract.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivers/frame_source.hpp"
#include "drivers/open_source.hpp"
#include "drivers/source_uri.hpp"

namespace emalive::drivers {
namespace {

using ::testing::HasSubstr;

std::string errorOf(const std::string& uri) {
  try {
    parseSourceUri(uri);
  } catch (const SourceUriError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SourceUri, ParsesReplayWithAllParameters) {
  auto o = std::get<ReplayOptions>(parseSourceUri("replay:/data/0001.amp?speed=2.5&loop=1&start=3&rate=25"));
  EXPECT_EQ(o.path, "/data/0001.amp");
  EXPECT_DOUBLE_EQ(o.speed, 2.5);
  EXPECT_TRUE(o.loop);
  EXPECT_DOUBLE_EQ(o.start_s, 3.0);
  EXPECT_DOUBLE_EQ(o.rate_hz, 25.0);
  auto d = std::get<ReplayOptions>(parseSourceUri("replay:x.amp"));
  EXPECT_DOUBLE_EQ(d.speed, 1.0);
  EXPECT_FALSE(d.loop);
}

TEST(SourceUri, ParsesSerial) {
  auto o = std::get<SerialOptions>(parseSourceUri("serial:/dev/ttyUSB0?baud=115200&flow=hardware"));
  EXPECT_EQ(o.device, "/dev/ttyUSB0");
  EXPECT_EQ(o.baud, 115200u);
  EXPECT_EQ(o.flow, FlowControl::Hardware);
  EXPECT_EQ(std::get<SerialOptions>(parseSourceUri("serial:/dev/ttyACM1")).baud, 921600u);
}

TEST(SourceUri, ParsesUsb) {
  auto o = std::get<UsbOptions>(parseSourceUri("usb:1d6b:0ABC?serial=EMA01&endpoint=0x82&transfers=8"));
  EXPECT_EQ(o.vid, 0x1d6b);
  EXPECT_EQ(o.pid, 0x0abc);
  EXPECT_EQ(o.serial, "EMA01");
  EXPECT_EQ(o.endpoint, 0x82);
  EXPECT_EQ(o.transfers, 8);
}

TEST(SourceUri, ParsesSynthWithAndWithoutQuestionMark) {
  auto a = std::get<SynthOptions>(parseSourceUri("synth:seed=7&noise=0.01"));
  EXPECT_EQ(a.seed, 7u);
  EXPECT_DOUBLE_EQ(a.noise, 0.01);
  auto b = std::get<SynthOptions>(parseSourceUri("synth:?seed=8"));
  EXPECT_EQ(b.seed, 8u);
  auto c = std::get<SynthOptions>(parseSourceUri("synth:"));
  EXPECT_EQ(c.seed, 1u);
}

TEST(SourceUri, NamesTheWrongPart) {
  EXPECT_THAT(errorOf("nothing"), HasSubstr("missing scheme"));
  EXPECT_THAT(errorOf("tcp:host"), HasSubstr("unknown scheme 'tcp:'"));
  EXPECT_THAT(errorOf("replay:"), HasSubstr("needs a file path"));
  EXPECT_THAT(errorOf("replay:a.amp?sped=2"), HasSubstr("unknown parameter 'sped'"));
  EXPECT_THAT(errorOf("replay:a.amp?speed=fast"), HasSubstr("'speed=fast' is not a number"));
  EXPECT_THAT(errorOf("replay:a.amp?speed=-1"), HasSubstr("'speed=-1' is out of range"));
  EXPECT_THAT(errorOf("replay:a.amp?loop=maybe"), HasSubstr("'loop=maybe' is not a boolean"));
  EXPECT_THAT(errorOf("replay:a.amp?loop"), HasSubstr("'loop' is not of the form name=value"));
  EXPECT_THAT(errorOf("replay:a.amp?loop=1&loop=0"), HasSubstr("'loop' given twice"));
  EXPECT_THAT(errorOf("serial:/dev/x?baud=12x"), HasSubstr("'baud=12x' is not an integer"));
  EXPECT_THAT(errorOf("serial:/dev/x?flow=maybe"), HasSubstr("'flow=maybe'"));
  EXPECT_THAT(errorOf("usb:12345:0001"), HasSubstr("vendor id '12345'"));
  EXPECT_THAT(errorOf("usb:1234:zz01"), HasSubstr("product id 'zz01'"));
  EXPECT_THAT(errorOf("usb:1234"), HasSubstr("needs VID:PID"));
  EXPECT_THAT(errorOf("usb:1234:0001?endpoint=0x01"), HasSubstr("not an IN endpoint"));
  EXPECT_THAT(errorOf("synth:seed=x"), HasSubstr("'seed=x' is not an integer"));
  // The whole URI is quoted too.
  EXPECT_THAT(errorOf("replay:a.amp?sped=2"), HasSubstr("'replay:a.amp?sped=2'"));
}

TEST(OpenSource, ReportsAMissingReplayFileAndAnUnregisteredSimulator) {
  EXPECT_THROW(openSource("replay:/nonexistent/0001.amp"), std::exception);
  EXPECT_THROW(openSource("bogus:x"), SourceUriError);
}

}  // namespace
}  // namespace emalive::drivers
