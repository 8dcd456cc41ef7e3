// evaluateHealth (server/daemon/health.hpp): what /healthz answers for each state of the parts.
#include "server/daemon/health.hpp"

#include <gtest/gtest.h>

using namespace emalive::server;

namespace {

// A session that streams solved frames: healthy.
HealthInputs streaming() {
  HealthInputs in;
  in.running = true;
  in.source_state = "streaming";
  in.any_valid_frame = true;
  in.valid_frame_age_s = 0.01;
  in.frames = 1000;
  in.solver_failure_rate = 0.0;
  return in;
}

}  // namespace

TEST(Health, StreamingWithPosesIsOk) {
  const HealthReport r = evaluateHealth(streaming(), HealthLimits{});
  EXPECT_EQ(r.level, HealthReport::Level::Ok);
  EXPECT_TRUE(r.serving());
  EXPECT_EQ(r.summary(), "ok");
}

// The probe's case: 5 % of the link's bytes corrupted, no frame survives its CRC, the source
// keeps "connecting".
TEST(Health, NoValidFrameForLongerThanTheLimitIsUnhealthyWithTheSourcesCounts) {
  HealthInputs in = streaming();
  in.source_state = "connecting";
  in.any_valid_frame = false;
  in.valid_frame_age_s = 20.0;
  in.frames = 0;
  in.crc_errors = 3273;
  in.solver_failure_rate.reset();
  const HealthReport r = evaluateHealth(in, HealthLimits{2.0, 0.5});
  EXPECT_EQ(r.level, HealthReport::Level::Unhealthy);
  EXPECT_FALSE(r.serving());
  ASSERT_EQ(r.reasons.size(), 1u);
  EXPECT_NE(r.reasons[0].find("no valid frame since start, 20.0 s (limit 2.0 s; source connecting"), std::string::npos) << r.reasons[0];
  EXPECT_NE(r.reasons[0].find("3273 CRC errors"), std::string::npos) << r.reasons[0];
}

TEST(Health, AFrameAgeWithinTheLimitIsOkAndJustBeyondItIsNot) {
  HealthInputs in = streaming();
  in.source_state = "stalled";
  in.valid_frame_age_s = 1.9;
  EXPECT_TRUE(evaluateHealth(in, HealthLimits{2.0, 0.5}).serving());
  in.valid_frame_age_s = 2.1;
  const HealthReport r = evaluateHealth(in, HealthLimits{2.0, 0.5});
  EXPECT_FALSE(r.serving());
  EXPECT_NE(r.summary().find("no valid frame for 2.1 s"), std::string::npos) << r.summary();
}

TEST(Health, APausedReplayIsNotADeadDevice) {
  HealthInputs in = streaming();
  in.paused = true;
  in.valid_frame_age_s = 600;
  EXPECT_EQ(evaluateHealth(in, HealthLimits{}).level, HealthReport::Level::Ok);
  EXPECT_EQ(healthJson(evaluateHealth(in, HealthLimits{}), in, HealthLimits{})["parts"]["source"]["state"], "paused");
}

TEST(Health, FramesWhoseSensorsAllFailAreNoValidFramesAndTheSolverRateIsNamed) {
  HealthInputs in = streaming();
  in.valid_frame_age_s = 5.0;
  in.solver_failure_rate = 1.0;
  const HealthReport r = evaluateHealth(in, HealthLimits{2.0, 0.5});
  EXPECT_EQ(r.level, HealthReport::Level::Unhealthy);
  EXPECT_NE(r.summary().find("the solver places no pose for 100 % of sensor samples"), std::string::npos) << r.summary();
  EXPECT_NE(r.summary().find("solver fails 100 % of sensor samples (limit 50 %)"), std::string::npos) << r.summary();
}

TEST(Health, AHighSolverFailureRateWithSomePosesIsDegradedButServing) {
  HealthInputs in = streaming();
  in.solver_failure_rate = 0.6;
  const HealthReport r = evaluateHealth(in, HealthLimits{2.0, 0.5});
  EXPECT_EQ(r.level, HealthReport::Level::Degraded);
  EXPECT_TRUE(r.serving());
  EXPECT_EQ(r.summary(), "degraded: solver fails 60 % of sensor samples (limit 50 %)");
  in.solver_failure_rate = 0.4;
  EXPECT_EQ(evaluateHealth(in, HealthLimits{2.0, 0.5}).level, HealthReport::Level::Ok);
}

TEST(Health, SourceErrorDisconnectAndEndOfReplayAreUnhealthy) {
  HealthInputs in = streaming();
  in.source_state = "disconnected";
  in.source_reason = "open /dev/ttyUSB0: No such file or directory";
  EXPECT_EQ(evaluateHealth(in, HealthLimits{}).summary(), "source disconnected: open /dev/ttyUSB0: No such file or directory");
  in = streaming();
  in.source_state = "error";
  EXPECT_FALSE(evaluateHealth(in, HealthLimits{}).serving());
  in = streaming();
  in.source_finished = true;
  in.valid_frame_age_s = 100;
  EXPECT_EQ(evaluateHealth(in, HealthLimits{}).summary(), "source finished (end of the replay)");
  in = streaming();
  in.running = false;
  EXPECT_EQ(evaluateHealth(in, HealthLimits{}).summary(), "pipeline not running");
}

TEST(Health, AFailedRecordingIsUnhealthyAndDroppedFramesDegrade) {
  HealthInputs in = streaming();
  in.recording = true;
  in.recording_dropped = 12;
  EXPECT_EQ(evaluateHealth(in, HealthLimits{}).summary(), "degraded: recording lost 12 frames to a full queue");
  in.recording_error = "write recordings/0001.amp: No space left on device";
  const HealthReport r = evaluateHealth(in, HealthLimits{});
  EXPECT_FALSE(r.serving());
  EXPECT_EQ(r.reasons.front(), "recording failed: write recordings/0001.amp: No space left on device");
  EXPECT_EQ(healthJson(r, in, HealthLimits{})["parts"]["recording"]["state"], "unhealthy");
}

TEST(Health, TheDetailCarriesEveryPartWithItsFigures) {
  HealthInputs in = streaming();
  in.crc_errors = 7;
  in.clients = 3;
  const nlohmann::json j = healthJson(evaluateHealth(in, HealthLimits{}), in, HealthLimits{});
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["reasons"].empty());
  EXPECT_EQ(j["parts"]["source"]["crc_errors"], 7);
  EXPECT_EQ(j["parts"]["source"]["max_frame_age_s"], 2.0);
  EXPECT_EQ(j["parts"]["solver"]["state"], "ok");
  EXPECT_EQ(j["parts"]["recording"]["state"], "off");
  EXPECT_EQ(j["parts"]["clients"]["connected"], 3);
  in.solver_failure_rate.reset();
  EXPECT_EQ(healthJson(evaluateHealth(in, HealthLimits{}), in, HealthLimits{})["parts"]["solver"]["state"], "not used");
}
