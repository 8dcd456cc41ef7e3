#pragma once
// The live pipeline of `emalive serve`:
//   source thread (drivers::FrameSource) → FrameQueue (bounded, drop-oldest, counted)
//     → processing thread (FrameProcessor: the stage list solve|poses → head → rig → palate)
//     → Hub fan-out.
// The source thread only copies the frame into the queue and, while recording, into the
// Recorder's own queue, so neither processing nor clients can block acquisition, and clients
// coming and going never touch the recording. The Daemon is also the hub's HubHandler
// (session, status, metrics, commands).
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "drivers/frame_source.hpp"
#include "protocol/formats/bvh.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/daemon/daemon_config.hpp"
#include "server/daemon/builtin_session.hpp"
#include "server/daemon/frame_processor.hpp"
#include "server/daemon/health.hpp"
#include "server/hub/hub.hpp"
#include "server/pipeline/frame_queue.hpp"
#include "server/pipeline/recorder.hpp"
#include "server/pipeline/target_log.hpp"
#include "server/daemon/template_player.hpp"

namespace emalive::server {

class Daemon : public HubHandler, private drivers::FrameSink {
 public:
  // Opens the source (not started) and builds the processor. Throws on a bad source URI
  // (drivers::SourceUriError), an unreadable file (protocol::FormatError) or a layout error.
  // processor null: the SolverProcessor for the config.
  explicit Daemon(DaemonConfig config, std::unique_ptr<FrameProcessor> processor = nullptr);
  ~Daemon() override;  // stop()

  // Starts listening (throws std::runtime_error naming the address), then processing, the
  // recording if configured, and the source.
  void start();
  // Clean shutdown: stop the source, drain processing, close clients with 1001, stop and sync
  // the recording. Idempotent.
  void stop();

  std::uint16_t port() const { return hub_->port(); }
  const DaemonConfig& config() const { return config_; }
  Hub& hub() { return *hub_; }
  // Frames that went through processing and were published.
  std::uint64_t framesProcessed() const { return processed_.load(); }

  // HubHandler (network thread)
  nlohmann::json session() override;
  std::string meshTopology() override;
  nlohmann::json status() override;
  std::string metrics() override;
  HealthReply health() override;
  std::string bvhHeader(double frame_rate_hz) override;
  CommandOutcome command(const protocol::CommandRequest& command) override;

 private:
  // FrameSink (source thread)
  void onFrame(const protocol::Frame& frame) override;
  void onStatus(const drivers::SourceStatus& status) override;

  void processLoop();
  void publish(const protocol::Frame& frame, PipelineFrame& processed);
  // Sensor names: the layout's, replaced by the device's own labels (RTC3D tools) once known.
  std::shared_ptr<const std::vector<std::string>> sensorNames() const;
  void refreshSensorNames();
  CommandOutcome startRecording(const std::string& sub_dir);
  CommandOutcome stopRecording();
  // A recording path as clients see it: relative to recording.dir ("." for the folder itself).
  std::string recordingRelative(const std::filesystem::path& path) const;
  std::string sourceKind() const;
  double rateHz() const;

  DaemonConfig config_;
  core::SensorLayout layout_;
  std::shared_ptr<const std::vector<std::string>> names_;  // std::atomic_load / atomic_store
  std::atomic<bool> names_dirty_{true};
  std::unique_ptr<BuiltinSession> builtin_;  // the file behind replay:builtin; outlives source_
  std::unique_ptr<drivers::FrameSource> source_;
  std::unique_ptr<FrameProcessor> processor_;
  std::unique_ptr<Hub> hub_;
  bool commands_enabled_ = true;  // the hub's rule (commandsDisabled), decided once from the config
  FrameQueue queue_;
  protocol::BvhLayout bvh_layout_;
  double wall_minus_steady_s_ = 0;  // wall clock = steady clock + this

  std::thread processing_;
  std::atomic<bool> stop_processing_{false};
  std::atomic<bool> running_{false};
  std::mutex lifecycle_mutex_;
  bool started_ = false, stopped_ = false;

  std::mutex recorder_mutex_;  // guards recorder_ (held only to copy the pointer or push)
  std::shared_ptr<Recorder> recorder_;
  std::shared_ptr<Recorder> currentRecorder();  // a copy of recorder_, taken under its mutex
  // The biofeedback log of the current recording (NNNN.targets.jsonl); its own mutex, so the
  // processing thread never waits for the source thread's recorder pushes.
  std::mutex target_log_mutex_;
  std::shared_ptr<TargetLog> target_log_;
  void logTargets(const std::vector<std::string>& lines);
  // A new target set (command or start): to the hub at once and into the log.
  void announceTargetSet(std::string message);
  std::string initial_target_set_;  // from pipeline.targets / --targets, for the hub before it starts
  // The template tongue: loaded by template_start (network thread), played by the processing
  // thread. The mutex is held by a command only to swap the player in or out.
  std::optional<PipelineOptions> pipeline_options_;  // the live pipeline's (none with an injected processor)
  std::mutex template_mutex_;
  std::unique_ptr<TemplatePlayer> template_;
  std::optional<double> template_start_device_s_;  // the live device time of its first frame
  PipelineFrame template_frame_;
  void playTemplate(const protocol::Frame& frame, PublishedFrame& out);
  CommandOutcome templateCommand(const protocol::CommandRequest& cmd);
  nlohmann::json templateStatus();
  CommandOutcome targetsCommand(const protocol::CommandRequest& cmd);
  std::mutex record_command_mutex_;  // serialises start/stop of recordings

  std::atomic<std::uint64_t> processed_{0}, solver_failures_{0};
  // Health (health.hpp): the last frame with a pose; the origin of the age before one (start,
  // and again on resume/seek: a paused replay is not a dead device).
  std::atomic<std::int64_t> last_valid_ns_{0}, age_origin_ns_{0};
  std::atomic<bool> any_valid_{false};
  // Exponential average, over about kSolverRateFrames frames, of the share of solvable sensor
  // samples without a pose; < 0 until a frame was solved. Written by the processing thread only.
  static constexpr double kSolverRateFrames = 200;
  std::atomic<double> solver_failure_rate_{-1.0};
  std::atomic<double> last_t_device_s_{0.0};
  std::atomic<bool> paused_{false};
  std::atomic<double> speed_{1.0};
  std::optional<double> replay_duration_s_;
  std::atomic<std::uint64_t> layout_mismatch_frames_{0};
  std::vector<protocol::PosRecord> records_;  // processing thread: the BVH line's records  // frames with another sensor count than the layout
  LatencyStats queue_latency_, processing_latency_;
};

}  // namespace emalive::server
