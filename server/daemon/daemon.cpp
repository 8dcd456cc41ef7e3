#include "server/daemon/daemon.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "drivers/replay/replay_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/format_error.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/palate_json.hpp"
#include "server/daemon/sim_generator.hpp"
#include "server/daemon/solver_processor.hpp"

namespace emalive::server {
namespace {

// The text of a file named by configuration key `key` (pipeline.head_frame, pipeline.palate).
std::string readFile(const std::string& path, const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw protocol::FormatError::inFile(path, "a readable file (key " + key + ")", "cannot open it");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double wallS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

core::SensorLayout layoutByName(const std::string& name) {
  auto layout = core::builtinLayout(name);
  if (!layout) throw std::runtime_error("layout '" + name + "' is unknown (built in: mngu0, ag501-greek)");
  return *layout;
}

std::string bvhSafe(const std::string& name, std::size_t index) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return s.empty() ? "ch" + std::to_string(index + 1) : s;
}

HubOptions hubOptions(const DaemonConfig& c, double rate_hz) {
  HubOptions o;
  o.bind_address = c.bind == "localhost" ? "127.0.0.1" : c.bind;
  o.port = c.port;
  o.viewer_token = c.viewer_token;
  o.control_token = c.control_token;
  o.allowed_origins = c.allowed_origins;
  o.static_root = resolveWebRoot(c);
  o.max_message_bytes = c.max_message_bytes;
  o.message_rate_hz = c.messages_per_s;
  o.message_burst = c.message_burst;
  o.client_buffer_bytes = c.client_buffer_bytes;
  o.slow_close_s = c.slow_client_close_s;
  o.ping_interval_s = c.ping_interval_s;
  o.pong_timeout_s = c.pong_timeout_s;
  o.max_clients = c.max_clients;
  o.source_rate_hz = rate_hz;
  o.mesh_keyframe_interval = c.mesh_keyframe_interval;
  return o;
}

CommandOutcome failure(protocol::ErrorCode code, std::string message) {
  CommandOutcome o;
  o.ok = false;
  o.code = code;
  o.error = std::move(message);
  return o;
}

}  // namespace

Daemon::Daemon(DaemonConfig config, std::unique_ptr<FrameProcessor> processor)
    : config_(std::move(config)),
      layout_(layoutByName(config_.layout)),
      queue_(config_.queue_frames, OverflowPolicy::DropOldest) {
  const drivers::SourceSpec spec = drivers::parseSourceUri(config_.source);
  source_ = openSimulatedOrDeviceSource(config_.source, &layout_, builtin_);
  if (auto* r = std::get_if<drivers::ReplayOptions>(&spec)) speed_ = r->speed;
  if (auto* s = std::get_if<drivers::SynthOptions>(&spec)) speed_ = s->speed;
  if (auto* replay = dynamic_cast<drivers::ReplaySource*>(source_.get()))
    replay_duration_s_ = double(replay->samples()) / rateHz();

  if (processor) {
    processor_ = std::move(processor);
  } else {
    SolverProcessorOptions o;
    o.solver.sample_rate_hz = rateHz();
    o.polarity = config_.polarity == "old" ? core::T6Polarity::Old : core::T6Polarity::New;
    o.head_frame = config_.coordinates == "head";
    if (!config_.head_frame.empty()) o.given_head_frame = core::headFrameFromJson(readFile(config_.head_frame, "pipeline.head_frame"), config_.head_frame);
    if (!config_.palate.empty())
      o.palate_contour_mm = core::palateFromJson(readFile(config_.palate, "pipeline.palate"), config_.palate).contour.points_mm;
    o.rig = !config_.rig.empty();
    o.rig_file = config_.rig;
    o.debug_delay_us = config_.debug_processing_delay_us;
    processor_ = std::make_unique<SolverProcessor>(layout_, o);
  }
  for (int c = 0; c < processor_->channels(); ++c) {
    const std::string name = c < layout_.channelCount() ? layout_.channels[c].name : "";
    names_.push_back(name.empty() ? "ch" + std::to_string(c + 1) : name);
    bvh_layout_.names.push_back(bvhSafe(names_.back(), c));
  }
  bvh_layout_.rate_hz = rateHz();
  wall_minus_steady_s_ = wallS() - double(steadyNs()) * 1e-9;
  hub_ = std::make_unique<Hub>(hubOptions(config_, rateHz()), *this);
}

Daemon::~Daemon() { stop(); }

double Daemon::rateHz() const {
  const double r = source_->rateHz();
  return r > 0 ? r : protocol::kAg500RateHz;
}

std::string Daemon::sourceKind() const {
  const auto colon = config_.source.find(':');
  return config_.source.substr(0, colon);
}

void Daemon::start() {
  std::lock_guard<std::mutex> lock(lifecycle_mutex_);
  if (started_) return;
  started_ = true;
  hub_->start();
  running_ = true;
  processing_ = std::thread([this] { processLoop(); });
  if (config_.recording_start) {
    CommandOutcome r = startRecording("");
    if (!r.ok) {
      lifecycle_mutex_.unlock();
      stop();
      lifecycle_mutex_.lock();
      throw std::runtime_error("cannot start the recording: " + r.error);
    }
  }
  source_->start(*this);
}

void Daemon::stop() {
  std::lock_guard<std::mutex> lock(lifecycle_mutex_);
  if (!started_ || stopped_) return;
  stopped_ = true;
  source_->stop();  // no onFrame after this returns
  queue_.close();
  stop_processing_ = true;
  if (processing_.joinable()) processing_.join();
  running_ = false;
  hub_->shutdown();
  stopRecording();
}

void Daemon::onFrame(const protocol::AmpFrame& frame) {
  queue_.push(frame);
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  if (recorder_) recorder_->onFrame(frame);
}

void Daemon::onStatus(const drivers::SourceStatus& status) {
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (recorder_) recorder_->onStatus(status);
  }
  hub_->statusChanged();
}

void Daemon::processLoop() {
  protocol::AmpFrame frame;
  ProcessedFrame processed;
  for (;;) {
    if (!queue_.pop(frame, std::chrono::milliseconds(100))) {
      if (stop_processing_) break;
      continue;
    }
    const std::int64_t t0 = steadyNs();
    if (frame.t_received_ns) queue_latency_.record(double(t0 - frame.t_received_ns) * 1e-9);
    try {
      processor_->process(frame, processed);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "emalive serve: processing error on frame %llu: %s\n",
                   static_cast<unsigned long long>(frame.seq), e.what());
      continue;
    }
    processing_latency_.record(double(steadyNs() - t0) * 1e-9);
    publish(frame, processed);
  }
}

void Daemon::publish(const protocol::AmpFrame& frame, ProcessedFrame& processed) {
  auto out = std::make_shared<PublishedFrame>();
  protocol::CoilFrame coils;
  coils.times.seq = frame.seq;
  coils.times.t_device_s = frame.t_device_s;
  coils.times.t_received_s = frame.t_received_ns ? double(frame.t_received_ns) * 1e-9 + wall_minus_steady_s_ : wallS();
  coils.times.t_processed_s = wallS();
  coils.sensors = processed.coils;
  out->times = coils.times;
  out->t_received_ns = frame.t_received_ns;
  out->coils_json = protocol::encodeCoilsJson(coils, names_);
  out->coils_binary = protocol::encodeCoilsBinary(coils);
  if (processed.records.size() == bvh_layout_.names.size()) {
    out->bvh_line = protocol::bvhMotionLine(bvh_layout_, processed.records.data());
    while (!out->bvh_line.empty() && (out->bvh_line.back() == '\n' || out->bvh_line.back() == '\r'))
      out->bvh_line.pop_back();
  }
  out->mesh = processed.mesh;
  if (!processed.palate_message.empty())
    out->palate_message = std::make_shared<const std::string>(std::move(processed.palate_message));
  solver_failures_.fetch_add(static_cast<std::uint64_t>(processed.solver_failures));
  last_t_device_s_ = frame.t_device_s;
  processed_.fetch_add(1);
  out->t_published_ns = steadyNs();
  hub_->publish(std::move(out));
}

// ---- HubHandler ----------------------------------------------------------------------------

nlohmann::json Daemon::session() {
  protocol::SessionInfo s;
  s.server = std::string("emalive ") + EMALIVE_VERSION;
  s.source_uri = config_.source;
  s.source_kind = sourceKind();
  s.source_state = drivers::toString(source_->status().state);
  s.rate_hz = rateHz();
  for (std::size_t c = 0; c < names_.size(); ++c) {
    const bool known = c < layout_.channels.size();
    s.sensors.push_back({names_[c], known ? core::roleName(layout_.channels[c].role) : "other", int(c) + 1});
    if (known && core::isReferenceRole(layout_.channels[c].role)) s.reference_sensors.push_back(names_[c]);
  }
  s.control_token_required = !config_.control_token.empty();
  if (replay_duration_s_) s.replay = protocol::ReplayInfo{*replay_duration_s_, true};
  s.rig = processor_->rigInfo();
  s.live_palate = processor_->livePalate();
  nlohmann::json hello = protocol::makeHello(s);
  hello["coordinates"] = config_.coordinates;
  if (builtin_) hello["source_description"] = builtin_->description();
  return hello;
}

std::string Daemon::meshTopology() { return processor_->meshTopology(); }

nlohmann::json Daemon::status() {
  protocol::StatusInfo s;
  s.t_sent_s = wallS();
  const drivers::SourceStatus st = source_->status();
  const drivers::SourceCounters sc = source_->counters();
  s.source = {drivers::toString(st.state), st.reason, sourceKind(), sc.frames, sc.gaps, sc.crc_errors, sc.resyncs, sc.reconnects};
  s.pipeline = {processed_.load(), queue_.dropped(), solver_failures_.load()};
  s.latency.processing_p50_ms = processing_latency_.recentPercentile(0.5) * 1e3;
  s.latency.processing_p99_ms = processing_latency_.recentPercentile(0.99) * 1e3;
  s.latency.send_p50_ms = hub_->sendLatency().recentPercentile(0.5) * 1e3;
  s.latency.send_p99_ms = hub_->sendLatency().recentPercentile(0.99) * 1e3;
  std::shared_ptr<Recorder> rec;
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    rec = recorder_;
  }
  if (rec) {
    s.recording.active = true;
    s.recording.dir = rec->ampPath().parent_path().string();
    s.recording.sweep = rec->ampPath().filename().string();
    s.recording.frames = rec->stats().frames_written;
  }
  if (replay_duration_s_)
    // Device time runs on across loops (seq = index + loops x samples); the position is in the file.
    s.replay = protocol::ReplayStatusInfo{paused_.load(), speed_.load(),
                                          std::fmod(last_t_device_s_.load(), *replay_duration_s_), *replay_duration_s_};
  nlohmann::json j = protocol::makeStatus(s);
  if (rec && !rec->error().empty()) j["recording"]["error"] = rec->error();  // e.g. disk full, names the file
  return j;
}

std::string Daemon::metrics() {
  std::string out;
  const auto line = [&](const char* name, const char* help, const char* type, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" + name + " " + buf + "\n";
  };
  const drivers::SourceCounters sc = source_->counters();
  line("emalive_source_frames_total", "Frames delivered by the source.", "counter", double(sc.frames));
  line("emalive_source_gaps_total", "Sequence jumps seen by the source.", "counter", double(sc.gaps));
  line("emalive_source_missing_frames_total", "Frames lost in those jumps.", "counter", double(sc.missing_frames));
  line("emalive_source_crc_errors_total", "Link frames dropped for a bad CRC or header.", "counter", double(sc.crc_errors));
  line("emalive_source_resyncs_total", "Link decoder resynchronisations.", "counter", double(sc.resyncs));
  line("emalive_source_reconnects_total", "Reconnections after losing the device.", "counter", double(sc.reconnects));
  const std::string state = drivers::toString(source_->status().state);
  out += "# HELP emalive_source_state Current source state (1 for the current one).\n# TYPE emalive_source_state gauge\n";
  for (const char* s : {"connecting", "streaming", "stalled", "disconnected", "error"})
    out += std::string("emalive_source_state{state=\"") + s + "\"} " + (state == s ? "1" : "0") + "\n";
  line("emalive_frames_processed_total", "Frames solved and published.", "counter", double(processed_.load()));
  line("emalive_queue_drops_total", "Frames dropped by the processing queue (processing behind).", "counter", double(queue_.dropped()));
  line("emalive_solver_failures_total", "Sensor samples with valid input but no pose.", "counter", double(solver_failures_.load()));
  std::shared_ptr<Recorder> rec;
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    rec = recorder_;
  }
  line("emalive_recording_active", "1 while recording.", "gauge", rec ? 1.0 : 0.0);
  line("emalive_recording_frames", "Frames written to the current recording.", "gauge", rec ? double(rec->stats().frames_written) : 0.0);
  line("emalive_recording_dropped_frames", "Frames the current recording lost to a full queue.", "gauge", rec ? double(rec->stats().frames_dropped) : 0.0);
  out += "# HELP emalive_stage_latency_seconds Per-stage latency: queue (device frame in to processing), "
         "processing (solve + head correction), fanout (published to handed to a socket), total "
         "(device frame in to handed to a socket).\n# TYPE emalive_stage_latency_seconds histogram\n";
  queue_latency_.appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"queue\"");
  processing_latency_.appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"processing\"");
  hub_->sendLatency().appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"fanout\"");
  hub_->totalLatency().appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"total\"");
  return out;
}

std::optional<std::string> Daemon::unhealthyReason() {
  if (!running_) return std::string("pipeline not running");
  const drivers::SourceStatus st = source_->status();
  if (st.state == drivers::SourceState::Error || st.state == drivers::SourceState::Disconnected)
    return std::string("source ") + drivers::toString(st.state) + (st.reason.empty() ? "" : ": " + st.reason);
  if (source_->finished()) return std::string("source finished (end of the replay)");
  return std::nullopt;
}

std::string Daemon::bvhHeader(double frame_rate_hz) {
  protocol::BvhLayout l = bvh_layout_;
  l.rate_hz = frame_rate_hz;
  return protocol::bvhHeaderText(l, 0);
}

CommandOutcome Daemon::command(const protocol::CommandRequest& cmd) {
  using protocol::CommandName;
  using protocol::ErrorCode;
  drivers::PlaybackControl* playback = source_->playback();
  const bool playback_command = cmd.name == CommandName::Pause || cmd.name == CommandName::Resume ||
                                cmd.name == CommandName::Seek || cmd.name == CommandName::Speed;
  if (playback_command && !playback)
    return failure(ErrorCode::Unavailable, std::string(protocol::toString(cmd.name)) +
                                               ": only replay sources can be controlled (source is " + sourceKind() + ")");
  CommandOutcome ok;
  switch (cmd.name) {
    case CommandName::Pause:
    case CommandName::Resume:
      paused_ = cmd.name == CommandName::Pause;
      playback->pause(paused_);
      ok.result = {{"paused", paused_.load()}};
      return ok;
    case CommandName::Seek:
      if (replay_duration_s_ && cmd.position_s > *replay_duration_s_) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "seek position %g s is beyond the end (%g s)", cmd.position_s, *replay_duration_s_);
        return failure(ErrorCode::BadMessage, buf);
      }
      playback->seek(cmd.position_s);
      ok.result = {{"position_s", cmd.position_s}};
      return ok;
    case CommandName::Speed:
      speed_ = cmd.factor;
      playback->setSpeed(cmd.factor);
      ok.result = {{"speed", cmd.factor}};
      return ok;
    case CommandName::RecordStart: return startRecording(cmd.dir);
    case CommandName::RecordStop: {
      {
        std::lock_guard<std::mutex> lock(recorder_mutex_);
        if (!recorder_) return failure(ErrorCode::Unavailable, "record_stop: not recording");
      }
      return stopRecording();
    }
    case CommandName::CaptureBindPose:
      if (!processor_->requestBindPose(cmd.samples))
        return failure(ErrorCode::Unavailable, "capture_bind_pose: no rig is loaded");
      ok.result = {{"samples", cmd.samples}};
      return ok;
  }
  return failure(ErrorCode::BadMessage, "unknown command");
}

CommandOutcome Daemon::startRecording(const std::string& sub_dir) {
  namespace fs = std::filesystem;
  std::lock_guard<std::mutex> command_lock(record_command_mutex_);
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (recorder_)
      return failure(protocol::ErrorCode::Unavailable, "record_start: already recording to " + recorder_->ampPath().string());
  }
  fs::path dir = config_.recording_dir;
  if (!sub_dir.empty()) {
    // A client may only choose a folder below the configured one.
    const fs::path rel(sub_dir);
    bool safe = rel.is_relative();
    for (const auto& part : rel) safe = safe && part != ".." && part != ".";
    if (!safe)
      return failure(protocol::ErrorCode::BadMessage,
                     "record_start: 'args.dir' must be a relative folder without '..' (it is created below recording.dir)");
    dir /= rel;
  }
  RecorderOptions o;
  o.dir = dir;
  o.source = config_.source;
  o.rate_hz = rateHz();
  o.sync_interval = std::chrono::milliseconds(config_.recording_sync_interval_ms);
  auto rec = std::make_shared<Recorder>(o);
  drivers::FrameSource* src = source_.get();
  rec->setCountersProvider([src] { return src->counters(); });
  try {
    rec->start();
  } catch (const std::exception& e) {
    return failure(protocol::ErrorCode::Unavailable, std::string("record_start: ") + e.what());
  }
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    recorder_ = rec;
  }
  CommandOutcome ok;
  ok.result = {{"dir", rec->ampPath().parent_path().string()}, {"sweep", rec->ampPath().filename().string()}};
  return ok;
}

CommandOutcome Daemon::stopRecording() {
  std::lock_guard<std::mutex> command_lock(record_command_mutex_);
  std::shared_ptr<Recorder> rec;
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    rec.swap(recorder_);
  }
  CommandOutcome ok;
  if (!rec) return ok;
  rec->stop();  // drains, writes, fsyncs, final sidecar
  const RecorderStats st = rec->stats();
  ok.result = {{"file", rec->ampPath().string()},
               {"frames", st.frames_written},
               {"dropped", st.frames_dropped},
               {"error", rec->error()}};
  if (!rec->error().empty()) return failure(protocol::ErrorCode::Unavailable, "record_stop: " + rec->error());
  return ok;
}

}  // namespace emalive::server
