// The synthetic source with a generator of the test's own (the core simulator is passed in the
// same way by the program), and openSource("synth:…") with the generator it is given.
#include <gtest/gtest.h>

#include "drivers/open_source.hpp"
#include "drivers/synth/synth_source.hpp"
#include "tests/drivers/driver_test_support.hpp"

namespace emalive::drivers {
namespace {

SynthGenerator counting(int limit) {
  auto n = std::make_shared<int>(0);
  return [n, limit](protocol::Frame& f) {
    if (*n >= limit) return false;
    f.amp.fill(static_cast<float>(*n));
    ++*n;
    return true;
  };
}

TEST(SynthSource, NumbersAndPacesTheGeneratorsFrames) {
  SynthOptions o;
  o.rate_hz = 50;
  auto clock = std::make_shared<test::FakeClock>(0);
  SynthSource src(o, counting(10), clock);
  test::CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src.stop();
  auto got = sink.frames();
  ASSERT_EQ(got.size(), 10u);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(got[k].seq, k);
    EXPECT_EQ(got[k].amp[5], static_cast<float>(k));
    EXPECT_EQ(got[k].t_received_ns, static_cast<std::int64_t>(k) * 20'000'000);
    EXPECT_DOUBLE_EQ(got[k].t_device_s, k / 50.0);
  }
}

TEST(SynthSource, OpenSourceUsesTheGeneratorItIsGiven) {
  EXPECT_THROW(openSource("synth:seed=3"), SourceUriError);
  std::uint64_t seen_seed = 0;
  SourceContext context;
  context.synth_generator = [&](const SynthOptions& o) {
    seen_seed = o.seed;
    return counting(3);
  };
  auto src = openSource("synth:seed=3&speed=0", context);
  EXPECT_EQ(seen_seed, 3u);
  test::CollectingSink sink;
  src->start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Disconnected));
  src->stop();
  EXPECT_EQ(sink.frames().size(), 3u);
}

TEST(SynthSource, AGeneratorThatThrowsBecomesStatusError) {
  SynthOptions o;
  o.speed = 0;
  SynthSource src(o, [](protocol::Frame&) -> bool { throw std::runtime_error("model diverged"); });
  test::CollectingSink sink;
  src.start(sink);
  ASSERT_TRUE(sink.waitForState(SourceState::Error));
  src.stop();
  EXPECT_EQ(src.status().reason, "model diverged");
}

}  // namespace
}  // namespace emalive::drivers
