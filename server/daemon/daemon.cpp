#include "server/daemon/daemon.hpp"

#include "drivers/thread_priority.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "drivers/replay/replay_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/format_error.hpp"
#include "protocol/read_file.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/core/solve/head_frame_json.hpp"
#include "server/core/solve/palate_json.hpp"
#include "server/daemon/layout_files.hpp"
#include "server/daemon/sim_generator.hpp"
#include "server/daemon/stages/stage_pipeline.hpp"
#include "server/daemon/stages/targets_stage.hpp"
#include "server/core/targets/target_set_json.hpp"
#include "server/daemon/wire_poses.hpp"
#include "server/hub/prometheus_text.hpp"
#include "server/log/log.hpp"

namespace emalive::server {
namespace {

// The text of a file named by configuration key `key` (pipeline.head_frame, pipeline.palate).
std::string readFile(const std::string& path, const std::string& key) {
  return protocol::readWholeFile(path, "a readable file (key " + key + ")");
}

std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double wallS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string bvhSafe(const std::string& name, std::size_t index) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  return s.empty() ? "ch" + std::to_string(index + 1) : s;
}

HubOptions hubOptions(const DaemonConfig& c, double rate_hz) {
  HubOptions o;
  o.bind_address = c.http.bind == "localhost" ? "127.0.0.1" : c.http.bind;
  o.port = c.http.port;
  o.allowed_origins = c.http.allowed_origins;
  o.static_root = resolveWebRoot(c);
  o.tokens = c.security;
  o.limits = c.limits;
  o.source_rate_hz = rate_hz;
  o.mesh_keyframe_interval = c.stream.mesh_keyframe_interval;
  o.realtime_priority = c.pipeline.realtime_priority;
  return o;
}

// A path a client names below a folder of ours (recording.dir): relative, non-empty, no "..".
bool staysBelow(const std::filesystem::path& rel) {
  if (rel.empty() || !rel.is_relative()) return false;
  for (const auto& part : rel)
    if (part == "..") return false;
  return true;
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
      layout_(loadSensorLayout(config_.layout)),
      queue_(config_.pipeline.queue_frames, OverflowPolicy::DropOldest) {
  const drivers::SourceSpec spec = drivers::parseSourceUri(config_.source);
  source_ = openSimulatedOrDeviceSource(config_.source, &layout_, builtin_);
  source_->setRealtimePriority(config_.pipeline.realtime_priority);
  if (auto* r = std::get_if<drivers::ReplayOptions>(&spec)) speed_ = r->speed;
  if (auto* s = std::get_if<drivers::SynthOptions>(&spec)) speed_ = s->speed;
  replay_duration_s_ = source_->durationS();

  if (processor) {
    processor_ = std::move(processor);
  } else {
    PipelineOptions o;
    o.solver.sample_rate_hz = rateHz();
    // The solve stage is left out only when the source is known to deliver poses.
    o.solve = source_->frameKind() != protocol::FrameKind::Poses;
    o.polarity = config_.solver.polarity;
    o.head_frame = config_.pipeline.coordinates == Coordinates::Head;
    if (!config_.pipeline.head_frame.empty()) o.given_head_frame = core::headFrameFromJson(readFile(config_.pipeline.head_frame, "pipeline.head_frame"), config_.pipeline.head_frame);
    if (!config_.pipeline.palate.empty())
      o.palate_contour_mm = core::palateFromJson(readFile(config_.pipeline.palate, "pipeline.palate"), config_.pipeline.palate).contour.points_mm;
    o.rig = !config_.rig.empty();
    o.rig_file = config_.rig;
    o.debug_delay_us = config_.pipeline.debug_processing_delay_us;
    processor_ = std::make_unique<StagePipeline>(layout_, o);
    pipeline_options_ = o;
  }
  auto names = std::make_shared<std::vector<std::string>>();
  for (int c = 0; c < processor_->channels(); ++c) {
    const std::string name = c < layout_.channelCount() ? layout_.channels[c].name : "";
    names->push_back(name.empty() ? "ch" + std::to_string(c + 1) : name);
    bvh_layout_.names.push_back(bvhSafe(names->back(), c));
  }
  names_ = std::move(names);
  bvh_layout_.rate_hz = rateHz();
  wall_minus_steady_s_ = wallS() - double(steadyNs()) * 1e-9;
  if (!config_.targets.empty()) {
    TargetsStage* targets = processor_->targets();
    if (!targets) throw std::runtime_error("targets: this pipeline has no targets stage");
    core::TargetSet set = core::targetSetFromJson(readFile(config_.targets, "targets"), config_.targets);
    targets->loadTrajectories(set, std::filesystem::path(config_.targets).parent_path().string());
    initial_target_set_ = targets->setTargets(std::move(set));
  }
  HubOptions hub_options = hubOptions(config_, rateHz());
  commands_enabled_ = !hub_options.tokens.commandsDisabled();
  hub_ = std::make_unique<Hub>(std::move(hub_options), *this);
  if (!initial_target_set_.empty()) hub_->setTargetSet(std::make_shared<const std::string>(initial_target_set_));
}

Daemon::~Daemon() { stop(); }

double Daemon::rateHz() const {
  // A network device tells its rate once connected (RTC3D parameters, the cs5 layout); until
  // then, or for a device that never does, its measured rate, else the AG500's.
  if (const double r = source_->rateHz(); r > 0) return r;
  if (const double m = source_->device().measured_rate_hz; m > 0) return m;
  return protocol::kAg500RateHz;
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
  age_origin_ns_ = steadyNs();
  running_ = true;
  processing_ = std::thread([this] { processLoop(); });
  if (config_.recording.start) {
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

void Daemon::onFrame(const protocol::Frame& frame) {
  queue_.push(frame);
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  if (recorder_) recorder_->onFrame(frame);
}

void Daemon::onStatus(const drivers::SourceStatus& status) {
  names_dirty_ = true;  // a network device may have told its sensor labels and rate by now
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (recorder_) recorder_->onStatus(status);
  }
  hub_->statusChanged();
}

std::shared_ptr<const std::vector<std::string>> Daemon::sensorNames() const { return std::atomic_load(&names_); }

void Daemon::refreshSensorNames() {
  const std::vector<std::string> labels = source_->device().labels;
  if (labels.empty()) return;
  auto names = std::make_shared<std::vector<std::string>>(*sensorNames());
  bool changed = false;
  for (std::size_t c = 0; c < names->size() && c < labels.size(); ++c) {
    if (labels[c].empty() || labels[c] == (*names)[c]) continue;
    const std::string layout_name = c < layout_.channels.size() ? layout_.channels[c].name : "";
    if ((*names)[c] == layout_name)
      logging::logf(logging::Level::Info, "serve: sensor %zu is '%s' on the device (layout %s calls it '%s', role %s)", c + 1,
                   labels[c].c_str(), layout_.name.c_str(), layout_name.c_str(),
                   c < layout_.channels.size() ? core::roleName(layout_.channels[c].role) : "other");
    (*names)[c] = labels[c];
    changed = true;
  }
  if (changed) std::atomic_store(&names_, std::shared_ptr<const std::vector<std::string>>(std::move(names)));
}

void Daemon::processLoop() {
  if (const std::string why = drivers::setCurrentThreadRealtime(config_.pipeline.realtime_priority); !why.empty())
    logging::logf(logging::Level::Warn, "serve: processing keeps normal scheduling (%s)", why.c_str());
  protocol::Frame frame;
  PipelineFrame processed;
  bool told_mismatch = false;
  for (;;) {
    if (!queue_.pop(frame, std::chrono::milliseconds(100))) {
      if (stop_processing_) break;
      continue;
    }
    if (names_dirty_.exchange(false)) {
      refreshSensorNames();
      hub_->setSourceRate(rateHz());
    }
    if (frame.sensors != layout_.channelCount()) {
      layout_mismatch_frames_.fetch_add(1);
      if (!told_mismatch)
        logging::logf(logging::Level::Warn, "serve: the source delivers %d sensors, layout %s has %d: %s", int(frame.sensors),
                     layout_.name.c_str(), layout_.channelCount(),
                     frame.sensors > layout_.channelCount() ? "the extra sensors are not streamed (use --layout)"
                                                            : "the layout's extra channels stay missing (use --layout)");
      told_mismatch = true;
    }
    const std::int64_t t0 = steadyNs();
    if (frame.t_received_ns) queue_latency_.record(double(t0 - frame.t_received_ns) * 1e-9);
    try {
      processor_->process(frame, processed);
    } catch (const std::exception& e) {
      // At most one line per 10 s: a frame that fails may be followed by 200 a second like it.
      static logging::RateLimited limit;
      limit.logf(logging::Level::Error, "serve: processing error on frame %llu: %s",
                 static_cast<unsigned long long>(frame.seq), e.what());
      continue;
    }
    processing_latency_.record(double(steadyNs() - t0) * 1e-9);
    publish(frame, processed);
  }
}

void Daemon::publish(const protocol::Frame& frame, PipelineFrame& processed) {
  auto out = std::make_shared<PublishedFrame>();
  protocol::CoilFrame coils;
  coils.times.seq = frame.seq;
  coils.times.t_device_s = frame.t_device_s;
  coils.times.t_received_s = frame.t_received_ns ? double(frame.t_received_ns) * 1e-9 + wall_minus_steady_s_ : wallS();
  coils.times.t_processed_s = wallS();
  coils.sensors.resize(processed.poses.size());
  records_.resize(processed.poses.size());
  for (std::size_t c = 0; c < processed.poses.size(); ++c) {
    coils.sensors[c] = toWire(processed.poses[c]);
    records_[c] = toPosRecord(coils.sensors[c]);
  }
  out->times = coils.times;
  out->t_received_ns = frame.t_received_ns;
  out->coils_json = protocol::encodeCoilsJson(coils, *sensorNames());
  out->coils_binary = protocol::encodeCoilsBinary(coils);
  if (records_.size() == bvh_layout_.names.size()) {
    out->bvh_line = protocol::bvhMotionLine(bvh_layout_, records_.data());
    while (!out->bvh_line.empty() && (out->bvh_line.back() == '\n' || out->bvh_line.back() == '\r'))
      out->bvh_line.pop_back();
  }
  out->mesh = std::move(processed.mesh);
  out->targets_message = std::move(processed.targets_message);
  if (!processed.target_set_message.empty())
    out->target_set_message = std::make_shared<const std::string>(std::move(processed.target_set_message));
  out->target_events = std::move(processed.target_events);
  playTemplate(frame, *out);
  processed.target_events.clear();
  if (out->target_set_message || !out->target_events.empty()) {
    std::vector<std::string> lines;
    if (out->target_set_message) lines.push_back(*out->target_set_message);
    lines.insert(lines.end(), out->target_events.begin(), out->target_events.end());
    logTargets(lines);
  }
  if (!processed.palate_message.empty())
    out->palate_message = std::make_shared<const std::string>(std::move(processed.palate_message));
  solver_failures_.fetch_add(static_cast<std::uint64_t>(processed.solver_failures));
  if (processed.solver_inputs > 0) {
    const double share = double(processed.solver_failures) / double(processed.solver_inputs);
    const double prev = solver_failure_rate_.load(std::memory_order_relaxed);
    solver_failure_rate_.store(prev < 0 ? share : prev + (share - prev) / kSolverRateFrames, std::memory_order_relaxed);
  }
  if (std::any_of(processed.poses.begin(), processed.poses.end(), [](const PipelinePose& p) { return p.hasPose(); })) {
    last_valid_ns_ = steadyNs();
    any_valid_ = true;
  }
  last_t_device_s_ = frame.t_device_s;
  processed_.fetch_add(1);
  out->t_published_ns = steadyNs();
  hub_->publish(std::move(out));
}

std::shared_ptr<Recorder> Daemon::currentRecorder() {
  std::lock_guard<std::mutex> lock(recorder_mutex_);
  return recorder_;
}

// ---- HubHandler ----------------------------------------------------------------------------

nlohmann::json Daemon::session() {
  protocol::SessionInfo s;
  s.server = std::string("emalive ") + EMALIVE_VERSION;
  s.source_uri = config_.source;
  s.source_kind = sourceKind();
  s.source_state = drivers::toString(source_->status().state);
  s.rate_hz = rateHz();
  const auto names = sensorNames();
  for (std::size_t c = 0; c < names->size(); ++c) {
    const bool known = c < layout_.channels.size();
    s.sensors.push_back({(*names)[c], known ? core::roleName(layout_.channels[c].role) : "other", int(c) + 1});
    if (known && core::isReferenceRole(layout_.channels[c].role)) s.reference_sensors.push_back((*names)[c]);
  }
  s.control_token_required = !config_.security.control_token.empty();
  s.commands_enabled = commands_enabled_;
  if (replay_duration_s_) s.replay = protocol::ReplayInfo{*replay_duration_s_, true};
  s.rig = processor_->rigInfo();
  s.live_palate = processor_->livePalate();
  s.targets = processor_->targets() != nullptr;
  s.template_tongue = pipeline_options_.has_value();
  nlohmann::json hello = protocol::makeHello(s);
  hello["coordinates"] = toString(config_.pipeline.coordinates);
  hello["layout"] = layout_.name;
  const drivers::SourceDevice device = source_->device();
  hello["device"] = {{"model", device.model}, {"frames", device.frames}, {"sensors", device.sensors}};
  if (builtin_) hello["source_description"] = builtin_->description();
  return hello;
}

std::string Daemon::meshTopology() { return processor_->meshTopology(); }

nlohmann::json Daemon::status() {
  protocol::StatusInfo s;
  s.t_sent_s = wallS();
  const drivers::SourceStatus st = source_->status();
  const drivers::SourceCounters sc = source_->counters();
  s.source.state = drivers::toString(st.state);
  s.source.reason = st.reason;
  s.source.kind = sourceKind();
  s.source.frames = sc.frames;
  s.source.gaps = sc.gaps;
  s.source.crc_errors = sc.crc_errors;
  s.source.resyncs = sc.resyncs;
  s.source.reconnects = sc.reconnects;
  s.source.missing_frames = sc.missing_frames;
  s.source.repeats = sc.repeats;
  s.source.decode_errors = sc.decode_errors;
  s.source.stalls = sc.stalls;
  s.source.counter_resets = sc.counter_resets;
  const drivers::SourceDevice d = source_->device();
  s.source.device = {d.model, d.layout, d.frames, d.sensors, d.transmitters, d.nominal_rate_hz, d.measured_rate_hz,
                     d.has_sweep, d.sweep_recording, d.sweep_number, d.labels, d.peer};
  for (const StageLatency& l : processor_->stageLatencies())
    s.latency.stages.push_back({l.stage, l.stats->recentPercentile(0.5) * 1e3, l.stats->recentPercentile(0.99) * 1e3, l.stats->count()});
  s.pipeline = {processed_.load(), queue_.dropped(), solver_failures_.load()};
  s.latency.processing_p50_ms = processing_latency_.recentPercentile(0.5) * 1e3;
  s.latency.processing_p99_ms = processing_latency_.recentPercentile(0.99) * 1e3;
  s.latency.send_p50_ms = hub_->sendLatency().recentPercentile(0.5) * 1e3;
  s.latency.send_p99_ms = hub_->sendLatency().recentPercentile(0.99) * 1e3;
  s.latency.queue_p50_ms = queue_latency_.recentPercentile(0.5) * 1e3;
  s.latency.queue_p99_ms = queue_latency_.recentPercentile(0.99) * 1e3;
  s.latency.total_p50_ms = hub_->totalLatency().recentPercentile(0.5) * 1e3;
  s.latency.total_p99_ms = hub_->totalLatency().recentPercentile(0.99) * 1e3;
  const std::shared_ptr<Recorder> rec = currentRecorder();
  if (rec) {
    s.recording.active = true;
    s.recording.dir = recordingRelative(rec->dataPath().parent_path());
    s.recording.sweep = rec->dataPath().filename().string();
    s.recording.frames = rec->stats().frames_written;
  }
  if (replay_duration_s_)
    // Device time runs on across loops (seq = index + loops x samples); the position is in the file.
    s.replay = protocol::ReplayStatusInfo{paused_.load(), speed_.load(),
                                          std::fmod(last_t_device_s_.load(), *replay_duration_s_), *replay_duration_s_};
  nlohmann::json j = protocol::makeStatus(s);
  if (rec && !rec->error().empty()) j["recording"]["error"] = rec->error();  // e.g. disk full, names the file
  if (TargetsStage* targets = processor_->targets()) j["targets"] = nlohmann::json::parse(targets->summaryJson());
  j["template"] = templateStatus();
  return j;
}

std::string Daemon::metrics() {
  std::string out;
  PrometheusText text(out);
  const auto line = [&](const char* name, const char* help, const char* type, double v) { text.metric(name, help, type, v); };
  const drivers::SourceCounters sc = source_->counters();
  line("emalive_source_frames_total", "Frames delivered by the source.", "counter", double(sc.frames));
  line("emalive_source_gaps_total", "Sequence jumps seen by the source.", "counter", double(sc.gaps));
  line("emalive_source_missing_frames_total", "Frames lost in those jumps.", "counter", double(sc.missing_frames));
  line("emalive_source_crc_errors_total", "Link frames dropped for a bad CRC or header.", "counter", double(sc.crc_errors));
  line("emalive_source_resyncs_total", "Link decoder resynchronisations.", "counter", double(sc.resyncs));
  line("emalive_source_reconnects_total", "Reconnections after losing the device.", "counter", double(sc.reconnects));
  line("emalive_source_repeats_total", "Samples a polled device delivered again (dropped).", "counter", double(sc.repeats));
  line("emalive_source_decode_errors_total", "Device replies or packets that could not be decoded.", "counter", double(sc.decode_errors));
  line("emalive_source_stalls_total", "Times the source stalled (no frame for stall_ms).", "counter", double(sc.stalls));
  line("emalive_source_counter_resets_total", "Times the device counter went backwards (device restarted).", "counter", double(sc.counter_resets));
  const drivers::SourceDevice dev = source_->device();
  line("emalive_source_rate_hz", "Frame rate measured from the device's timestamps (or counters).", "gauge", dev.measured_rate_hz);
  const std::string state = drivers::toString(source_->status().state);
  text.family("emalive_source_state", "Current source state (1 for the current one).", "gauge");
  for (const char* s : {"connecting", "streaming", "stalled", "disconnected", "error"})
    text.sample("emalive_source_state", std::uint64_t{state == s ? 1u : 0u}, std::string("state=\"") + s + "\"");
  line("emalive_frames_processed_total", "Frames solved and published.", "counter", double(processed_.load()));
  line("emalive_queue_drops_total", "Frames dropped by the processing queue (processing behind).", "counter", double(queue_.dropped()));
  line("emalive_solver_failures_total", "Sensor samples with valid input but no pose.", "counter", double(solver_failures_.load()));
  const std::shared_ptr<Recorder> rec = currentRecorder();
  line("emalive_recording_active", "1 while recording.", "gauge", rec ? 1.0 : 0.0);
  line("emalive_recording_frames", "Frames written to the current recording.", "gauge", rec ? double(rec->stats().frames_written) : 0.0);
  line("emalive_recording_dropped_frames", "Frames the current recording lost to a full queue.", "gauge", rec ? double(rec->stats().frames_dropped) : 0.0);
  text.family("emalive_stage_latency_seconds",
              "Per-stage latency: queue (device frame in to processing), each processing stage (solve, poses, "
              "head, rig, palate), processing (all of them), fanout (published to handed to a socket), total "
              "(device frame in to handed to a socket).",
              "histogram");
  queue_latency_.appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"queue\"");
  for (const StageLatency& l : processor_->stageLatencies())
    l.stats->appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"" + l.stage + "\"");
  processing_latency_.appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"processing\"");
  hub_->sendLatency().appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"fanout\"");
  hub_->totalLatency().appendPrometheus(out, "emalive_stage_latency_seconds", "stage=\"total\"");
  return out;
}

HealthReply Daemon::health() {
  HealthInputs in;
  in.running = running_;
  const drivers::SourceStatus st = source_->status();
  const drivers::SourceCounters sc = source_->counters();
  in.source_state = drivers::toString(st.state);
  in.source_reason = st.reason;
  in.source_finished = source_->finished();
  in.paused = paused_;
  in.any_valid_frame = any_valid_;
  const std::int64_t since = std::max(last_valid_ns_.load(), age_origin_ns_.load());
  in.valid_frame_age_s = double(steadyNs() - since) * 1e-9;
  in.frames = sc.frames;
  in.crc_errors = sc.crc_errors;
  in.decode_errors = sc.decode_errors;
  in.gaps = sc.gaps;
  in.stalls = sc.stalls;
  in.reconnects = sc.reconnects;
  if (const double r = solver_failure_rate_.load(std::memory_order_relaxed); r >= 0) in.solver_failure_rate = r;
  const std::shared_ptr<Recorder> rec = currentRecorder();
  if (rec) {
    in.recording = true;
    in.recording_error = rec->error();
    in.recording_dropped = rec->stats().frames_dropped;
  }
  in.clients = hub_->counters().clients.load();
  in.slow_client_closes = hub_->counters().slow_closes.load();
  const HealthLimits& limits = config_.health;
  const HealthReport report = evaluateHealth(in, limits);
  return {report.serving(), report.summary(), healthJson(report, in, limits)};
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
      age_origin_ns_ = steadyNs();  // frames resume from here: their age counts from now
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
    case CommandName::SetTargets:
    case CommandName::TargetsStart:
    case CommandName::TargetsPause:
    case CommandName::TargetsResume:
    case CommandName::TargetsStop: return targetsCommand(cmd);
    case CommandName::TemplateStart:
    case CommandName::TemplateStop: return templateCommand(cmd);
  }
  return failure(ErrorCode::BadMessage, "unknown command");
}

CommandOutcome Daemon::targetsCommand(const protocol::CommandRequest& cmd) {
  using protocol::CommandName;
  TargetsStage* targets = processor_->targets();
  const char* what = protocol::toString(cmd.name);
  if (!targets) return failure(protocol::ErrorCode::Unavailable, std::string(what) + ": this server scores no targets");
  CommandOutcome ok;
  if (cmd.name == CommandName::SetTargets) {
    if (cmd.target_set_json.empty()) {
      announceTargetSet(targets->setTargets(std::nullopt));
      ok.result = {{"targets", 0}};
      return ok;
    }
    try {
      core::TargetSet set = core::targetSetFromJson(cmd.target_set_json, "targets message");
      // A client names recordings below the recording folder only (as record_start's dir).
      for (const core::Target& t : set.targets)
        if (t.trajectory) {
          if (!staysBelow(t.trajectory->file))
            return failure(protocol::ErrorCode::BadMessage,
                           "targets: a path's 'file' must be relative to recording.dir, without '..'");
        }
      targets->loadTrajectories(set, config_.recording.dir);
      const std::size_t n = set.targets.size();
      announceTargetSet(targets->setTargets(std::move(set)));
      ok.result = {{"targets", n}};
      return ok;
    } catch (const std::exception& e) {  // TargetSetError names the field; FormatError the file
      return failure(protocol::ErrorCode::BadMessage, std::string("targets: ") + e.what());
    }
  }
  static const std::pair<CommandName, TargetControl> kControl[] = {{CommandName::TargetsStart, TargetControl::Start},
                                                                   {CommandName::TargetsPause, TargetControl::Pause},
                                                                   {CommandName::TargetsResume, TargetControl::Resume},
                                                                   {CommandName::TargetsStop, TargetControl::Stop}};
  for (const auto& [name, control] : kControl)
    if (cmd.name == name) {
      std::string why;
      if (!targets->control(control, why)) return failure(protocol::ErrorCode::Unavailable, std::string(what) + ": " + why);
      ok.result = nlohmann::json::parse(targets->summaryJson());
      return ok;
    }
  return failure(protocol::ErrorCode::BadMessage, "unknown command");
}

CommandOutcome Daemon::templateCommand(const protocol::CommandRequest& cmd) {
  namespace fs = std::filesystem;
  if (cmd.name == protocol::CommandName::TemplateStop) {
    std::unique_ptr<TemplatePlayer> old;
    {
      std::lock_guard<std::mutex> lock(template_mutex_);
      old.swap(template_);
    }
    if (!old) return failure(protocol::ErrorCode::Unavailable, "template_stop: no template is playing");
    CommandOutcome ok;
    ok.result = {{"active", false}};
    return ok;  // `old` (its rig's collider thread) goes here, outside the mutex
  }
  if (!pipeline_options_) return failure(protocol::ErrorCode::Unavailable, "template_start: this server has no pipeline for a template");
  // Only recordings below the recording folder (as record_start's dir): clients never name
  // arbitrary files of the server.
  const fs::path rel(cmd.file);
  if (!staysBelow(rel))
    return failure(protocol::ErrorCode::BadMessage, "template_start: 'args.file' must be relative to recording.dir, without '..'");
  const fs::path file = fs::path(config_.recording.dir) / rel;
  std::error_code ec;
  if (!fs::is_regular_file(file, ec))
    return failure(protocol::ErrorCode::BadMessage, "template_start: no recording '" + cmd.file + "' in the recording folder");
  std::unique_ptr<TemplatePlayer> player;
  try {
    player = std::make_unique<TemplatePlayer>(file.string(), layout_, *pipeline_options_, cmd.loop);
  } catch (const std::exception& e) {
    return failure(protocol::ErrorCode::BadMessage, std::string("template_start: ") + e.what());
  }
  CommandOutcome ok;
  ok.result = {{"active", true}, {"file", cmd.file}, {"duration_s", player->durationS()}, {"loop", cmd.loop}};
  std::unique_ptr<TemplatePlayer> old;
  {
    std::lock_guard<std::mutex> lock(template_mutex_);
    old = std::move(template_);
    template_ = std::move(player);
    template_start_device_s_.reset();  // from the next live frame
  }
  return ok;
}

void Daemon::playTemplate(const protocol::Frame& frame, PublishedFrame& out) {
  std::lock_guard<std::mutex> lock(template_mutex_);
  if (!template_) return;
  if (!template_start_device_s_) template_start_device_s_ = frame.t_device_s;
  const double t = frame.t_device_s - *template_start_device_s_;
  template_->step(t, template_frame_);  // unchanged when the template sample is the same
  nlohmann::json sensors = nlohmann::json::array();
  const auto names = sensorNames();
  for (std::size_t c = 0; c < template_frame_.poses.size(); ++c) {
    const protocol::CoilPose w = toWire(template_frame_.poses[c]);
    auto num = [](float x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    sensors.push_back({{"name", c < names->size() ? (*names)[c] : "ch" + std::to_string(c + 1)},
                       {"pos", {num(w.pos_mm[0]), num(w.pos_mm[1]), num(w.pos_mm[2])}},
                       {"axis", {num(w.axis[0]), num(w.axis[1]), num(w.axis[2])}},
                       {"status", protocol::toString(w.status)}});
  }
  out.template_message = nlohmann::json{{"type", "template"},
                                        {"seq", frame.seq},
                                        {"t_device", frame.t_device_s},
                                        {"t_template", double(template_->sample()) / template_->rateHz()},
                                        {"sample", template_->sample()},
                                        {"loops", template_->loops()},
                                        {"sensors", std::move(sensors)}}
                             .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (template_frame_.mesh) out.template_mesh = protocol::encodeTemplateMesh(out.times, *template_frame_.mesh);
}

nlohmann::json Daemon::templateStatus() {
  std::lock_guard<std::mutex> lock(template_mutex_);
  if (!template_) return {{"active", false}};
  return {{"active", true},
          {"file", recordingRelative(template_->file())},
          {"duration_s", template_->durationS()},
          {"t_template", double(template_->sample()) / template_->rateHz()},
          {"loop", template_->looping()},
          {"loops", template_->loops()}};
}

void Daemon::announceTargetSet(std::string message) {
  logTargets({message});
  hub_->setTargetSet(std::make_shared<const std::string>(std::move(message)));
}

void Daemon::logTargets(const std::vector<std::string>& lines) {
  std::shared_ptr<TargetLog> log;
  {
    std::lock_guard<std::mutex> lock(target_log_mutex_);
    log = target_log_;
  }
  if (log)
    for (const std::string& l : lines) log->append(l);
}

std::string Daemon::recordingRelative(const std::filesystem::path& path) const {
  std::error_code ec;
  const std::filesystem::path rel = std::filesystem::relative(path, std::filesystem::absolute(config_.recording.dir, ec), ec);
  return ec || rel.empty() ? path.filename().string() : rel.generic_string();
}

CommandOutcome Daemon::startRecording(const std::string& sub_dir) {
  namespace fs = std::filesystem;
  std::lock_guard<std::mutex> command_lock(record_command_mutex_);
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    if (recorder_)
      return failure(protocol::ErrorCode::Unavailable, "record_start: already recording to " + recordingRelative(recorder_->dataPath()));
  }
  fs::path dir = config_.recording.dir;
  if (!sub_dir.empty()) {
    // A client may only choose a folder below the configured one.
    const fs::path rel(sub_dir);
    bool safe = staysBelow(rel);
    for (const auto& part : rel) safe = safe && part != ".";
    if (!safe)
      return failure(protocol::ErrorCode::BadMessage,
                     "record_start: 'args.dir' must be a relative folder without '..' (it is created below recording.dir)");
    dir /= rel;
  }
  RecorderOptions o;
  o.dir = dir;
  o.source = config_.source;
  o.rate_hz = rateHz();
  o.shape = Recorder::shapeOf(*source_);
  o.sync_interval = std::chrono::milliseconds(config_.recording.sync_interval_ms);
  auto rec = std::make_shared<Recorder>(o);
  drivers::FrameSource* src = source_.get();
  rec->setCountersProvider([src] { return src->counters(); });
  rec->setRateProvider([this] { return rateHz(); });
  try {
    rec->start();
  } catch (const std::exception& e) {
    return failure(protocol::ErrorCode::Unavailable, std::string("record_start: ") + e.what());
  }
  {
    // The log starts with the set in force (events follow as they happen).
    auto log = std::make_shared<TargetLog>(rec->stemPath().string() + ".targets.jsonl");
    if (TargetsStage* targets = processor_->targets())
      if (const std::string set = targets->setMessage(); !set.empty()) log->append(set);
    std::lock_guard<std::mutex> lock(target_log_mutex_);
    target_log_ = std::move(log);
  }
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    recorder_ = rec;
  }
  CommandOutcome ok;
  // Clients see the folder relative to recording.dir, never the server's absolute paths.
  ok.result = {{"dir", recordingRelative(rec->dataPath().parent_path())}, {"sweep", rec->dataPath().filename().string()}};
  return ok;
}

CommandOutcome Daemon::stopRecording() {
  std::lock_guard<std::mutex> command_lock(record_command_mutex_);
  std::shared_ptr<Recorder> rec;
  {
    std::lock_guard<std::mutex> lock(recorder_mutex_);
    rec.swap(recorder_);
  }
  std::shared_ptr<TargetLog> log;
  {
    std::lock_guard<std::mutex> lock(target_log_mutex_);
    log.swap(target_log_);
  }
  if (log) log->stop();
  CommandOutcome ok;
  if (!rec) return ok;
  rec->stop();  // drains, writes, fsyncs, final sidecar
  const RecorderStats st = rec->stats();
  ok.result = {{"file", recordingRelative(rec->dataPath())},
               {"frames", st.frames_written},
               {"dropped", st.frames_dropped},
               {"error", rec->error()}};
  if (!rec->error().empty()) return failure(protocol::ErrorCode::Unavailable, "record_stop: " + rec->error());
  return ok;
}

}  // namespace emalive::server
