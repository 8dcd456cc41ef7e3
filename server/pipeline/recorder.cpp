#include "server/pipeline/recorder.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <regex>
#include <stdexcept>

#include "drivers/clock.hpp"
#include "server/log/log.hpp"

namespace emalive::server {
namespace {

constexpr std::size_t kMaxStatusEvents = 1000;
constexpr std::size_t kMaxGapEntries = 100000;

std::string utcNow() {
  auto now = std::chrono::system_clock::now();
  std::time_t t = std::chrono::system_clock::to_time_t(now);
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

}  // namespace

int Recorder::nextSweepNumber(const std::filesystem::path& dir) {
  int best = 0;
  std::error_code ec;
  static const std::regex name(R"((\d{4,})\.(amp|pos|json))");
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::smatch m;
    std::string f = e.path().filename().string();
    if (std::regex_match(f, m, name)) best = std::max(best, std::stoi(m[1]));
  }
  return best + 1;
}

std::optional<FrameShape> Recorder::shapeOf(const drivers::FrameSource& source) {
  const std::optional<protocol::FrameKind> kind = source.frameKind();
  if (!kind) return std::nullopt;
  const drivers::SourceDevice d = source.device();
  return FrameShape{*kind, d.sensors, d.transmitters, false};
}

Recorder::Recorder(RecorderOptions options)
    : options_(std::move(options)), queue_(options_.queue_frames, OverflowPolicy::DropNewest) {}

Recorder::~Recorder() { stop(); }

void Recorder::setCountersProvider(std::function<drivers::SourceCounters()> provider) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_provider_ = std::move(provider);
}

void Recorder::setRateProvider(std::function<double()> provider) {
  std::lock_guard<std::mutex> lock(mutex_);
  rate_provider_ = std::move(provider);
}

double Recorder::rateNow() const {
  std::function<double()> provider;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    provider = rate_provider_;
  }
  const double r = provider ? provider() : 0.0;
  return r > 0 ? r : options_.rate_hz;
}

std::filesystem::path Recorder::dataPath() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return data_path_.empty() ? stem_ : data_path_;
}

bool Recorder::openFiles(const FrameShape& shape) {
  try {
    auto files = std::make_unique<RecordingFiles>(stem_, shape, rateNow());
    std::lock_guard<std::mutex> lock(mutex_);
    data_path_ = files->primaryPath();
    files_ = std::move(files);
    return true;
  } catch (const std::exception& e) {
    fail(e.what());
    return false;
  }
}

void Recorder::start() {
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec) throw std::runtime_error("cannot create " + options_.dir.string() + ": " + ec.message());
  char name[16];
  std::snprintf(name, sizeof name, "%04d", nextSweepNumber(options_.dir));
  stem_ = options_.dir / name;
  json_path_ = options_.dir / (std::string(name) + ".json");
  start_time_utc_ = utcNow();
  start_steady_ns_ = drivers::steadyNowNs();
  // The sidecar first: it reserves the number (exclusively), also before the data files exist.
  writeSidecar(false, true);
  if (!error_.empty()) throw std::runtime_error(error_);
  if (options_.shape && !openFiles(*options_.shape)) throw std::runtime_error(error_);
  writeSidecar(false);
  if (!error_.empty()) throw std::runtime_error(error_);
  started_ = true;
  writer_ = std::thread([this] { writerLoop(); });
}

void Recorder::stop() {
  if (!started_ || stopped_) return;
  stopped_ = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  queue_.close();
  writer_.join();
  files_.reset();
}

void Recorder::onFrame(const protocol::Frame& frame) { queue_.push(frame); }

void Recorder::onStatus(const drivers::SourceStatus& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (status_events_.size() >= kMaxStatusEvents) return;
  double t_s = static_cast<double>(drivers::steadyNowNs() - start_steady_ns_) * 1e-9;
  status_events_.push_back({{"t_s", t_s}, {"state", drivers::toString(status.state)}, {"reason", status.reason}});
}

RecorderStats Recorder::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  RecorderStats s = stats_;
  s.frames_dropped = queue_.dropped();
  return s;
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_;
}

void Recorder::fail(const std::string& what) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (error_.empty()) error_ = what;
}

void Recorder::writerLoop() {
  using Clock = std::chrono::steady_clock;
  auto next_sync = Clock::now() + options_.sync_interval;
  protocol::Frame f;
  for (;;) {
    auto now = Clock::now();
    auto wait = next_sync > now ? next_sync - now : Clock::duration::zero();
    if (queue_.pop(f, wait)) {
      append(f);
    } else {
      bool done;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done = stopping_;
      }
      if (done && queue_.size() == 0) break;
    }
    if (Clock::now() >= next_sync) {
      syncNow(false);
      next_sync = Clock::now() + options_.sync_interval;
    }
  }
  syncNow(true);
}

void Recorder::append(const protocol::Frame& frame) {
  if (write_failed_) return;  // the files end at the failure; later frames are not recorded
  const FrameShape shape = FrameShape::of(frame);
  if (!files_ && !openFiles(shape)) {
    write_failed_ = true;
    logging::logf(logging::Level::Error, "recorder: %s", error().c_str());
    return;
  }
  if (!(shape == files_->shape())) {
    flushPending();
    write_failed_ = true;
    fail("frame " + std::to_string(frame.seq) + ": the source now delivers " + shape.describe() +
         ", the recording holds " + files_->shape().describe() + "; recording stopped (start a new one)");
    logging::logf(logging::Level::Error, "recorder: %s", error().c_str());
    return;
  }
  files_->append(frame);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_frame_) {
      have_frame_ = true;
      first_seq_ = frame.seq;
      first_t_device_s_ = frame.t_device_s;
      first_t_received_ns_ = frame.t_received_ns;
    } else if (frame.seq != last_seq_ + 1) {
      ++stats_.gaps;
      if (gaps_.size() < kMaxGapEntries) {
        nlohmann::json g = {{"sample", stats_.frames_written}, {"after_seq", last_seq_}, {"next_seq", frame.seq}};
        g["missing"] = frame.seq > last_seq_ ? nlohmann::json(frame.seq - last_seq_ - 1) : nlohmann::json(nullptr);
        gaps_.push_back(std::move(g));
      }
    }
    last_seq_ = frame.seq;
    last_t_device_s_ = frame.t_device_s;
    last_t_received_ns_ = frame.t_received_ns;
    ++stats_.frames_written;
  }
  // Keep the write buffers bounded between syncs (whole samples only, so the files always are).
  if (files_->pendingSamples() >= 256) flushPending();
}

void Recorder::flushPending() {
  if (!files_ || write_failed_) return;
  const std::string error = files_->flush();
  if (error.empty()) return;
  write_failed_ = true;
  const std::uint64_t kept = files_->samplesOnDisk();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.frames_written = kept;
    nlohmann::json still = nlohmann::json::array();
    for (auto& g : gaps_)
      if (g["sample"].get<std::uint64_t>() < kept) still.push_back(std::move(g));
    gaps_ = std::move(still);
  }
  fail(error + "; recording stopped after " + std::to_string(kept) + " frames");
  logging::logf(logging::Level::Error, "recorder: %s", this->error().c_str());
}

void Recorder::syncNow(bool complete) {
  flushPending();
  if (files_) {
    if (const std::string e = files_->sync(); !e.empty()) fail(e);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.frames_synced = stats_.frames_written;
    ++stats_.syncs;
  }
  writeSidecar(complete);
}

void Recorder::writeSidecar(bool complete, bool exclusive) {
  std::function<drivers::SourceCounters()> provider;
  nlohmann::json j;
  const double rate_hz = rateNow();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    provider = counters_provider_;
    j["format"] = "emalive-recording-1";
    j["source"] = options_.source;
    j["start_time_utc"] = start_time_utc_;
    j["rate_hz"] = rate_hz;
    if (files_) {
      // "files" and "layouts" name every file; amp_file / pos_file / layout (the main file's)
      // are kept for readers of the first version of this sidecar.
      const nlohmann::json d = files_->describe();
      j["files"] = d["files"];
      j["layouts"] = d["layouts"];
      j["shape"] = d["shape"];
      if (d["files"].contains("amp")) j["amp_file"] = d["files"]["amp"];
      if (d["files"].contains("pos")) j["pos_file"] = d["files"]["pos"];
      j["layout"] = d["layouts"].contains("pos") ? d["layouts"]["pos"] : d["layouts"]["amp"];
    } else {
      j["files"] = nullptr;  // created at the first frame
    }
    j["complete"] = complete;
    j["frames"] = stats_.frames_synced;
    if (have_frame_) {
      j["first_seq"] = first_seq_;
      j["last_seq"] = last_seq_;
      j["first_t_device_s"] = first_t_device_s_;
      j["last_t_device_s"] = last_t_device_s_;
      j["first_t_received_ns"] = first_t_received_ns_;
      j["last_t_received_ns"] = last_t_received_ns_;
    }
    j["gaps"] = gaps_;
    j["recorder"] = {{"queue_capacity", queue_.capacity()},
                     {"queue_high_water", queue_.highWater()},
                     {"dropped_frames", queue_.dropped()},
                     {"gaps", stats_.gaps},
                     {"syncs", stats_.syncs}};
    j["status_events"] = status_events_;
    if (!error_.empty()) j["error"] = error_;
  }
  if (provider) {
    drivers::SourceCounters c = provider();
    j["source_counters"] = {{"frames", c.frames},         {"gaps", c.gaps},
                            {"missing_frames", c.missing_frames}, {"crc_errors", c.crc_errors},
                            {"resyncs", c.resyncs},       {"reconnects", c.reconnects},
                            {"bytes_received", c.bytes_received}};
  }
  std::string text = j.dump(1) + "\n";
  std::filesystem::path tmp = json_path_;
  tmp += ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fail("create " + tmp.string() + ": " + std::strerror(errno));
  bool ok = writeFully(fd, reinterpret_cast<const std::uint8_t*>(text.data()), text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) return fail("write " + tmp.string() + ": " + std::strerror(errno));
  if (exclusive) {
    // The first sidecar reserves the sweep number: link() fails if the name exists, and a reader
    // never sees the file empty.
    const bool linked = ::link(tmp.c_str(), json_path_.c_str()) == 0;
    const int err = errno;
    ::unlink(tmp.c_str());
    if (!linked) fail("cannot create " + json_path_.string() + ": " + std::strerror(err));
    return;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, json_path_, ec);
  if (ec) fail("rename " + tmp.string() + ": " + ec.message());
}

}  // namespace emalive::server
