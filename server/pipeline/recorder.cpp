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

namespace emalive::server {
namespace {

constexpr std::size_t kSampleBytes = 4 * protocol::kAg500ValuesPerFrame;  // 288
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

// Writes all n bytes; false on an error (errno set). *done: the bytes written before it.
bool writeAll(int fd, const std::uint8_t* p, std::size_t n, std::size_t* done = nullptr) {
  std::size_t written = 0;
  bool ok = true;
  while (written < n) {
    ssize_t w = ::write(fd, p + written, n - written);
    if (w < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    written += static_cast<std::size_t>(w);
  }
  if (done) *done = written;
  return ok;
}

}  // namespace

int Recorder::nextSweepNumber(const std::filesystem::path& dir) {
  int best = 0;
  std::error_code ec;
  static const std::regex name(R"((\d{4,})\.amp)");
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::smatch m;
    std::string f = e.path().filename().string();
    if (std::regex_match(f, m, name)) best = std::max(best, std::stoi(m[1]));
  }
  return best + 1;
}

Recorder::Recorder(RecorderOptions options)
    : options_(std::move(options)), queue_(options_.queue_frames, OverflowPolicy::DropNewest) {}

Recorder::~Recorder() { stop(); }

void Recorder::setCountersProvider(std::function<drivers::SourceCounters()> provider) {
  std::lock_guard<std::mutex> lock(mutex_);
  counters_provider_ = std::move(provider);
}

void Recorder::start() {
  std::error_code ec;
  std::filesystem::create_directories(options_.dir, ec);
  if (ec) throw std::runtime_error("cannot create " + options_.dir.string() + ": " + ec.message());
  char name[16];
  std::snprintf(name, sizeof name, "%04d", nextSweepNumber(options_.dir));
  amp_path_ = options_.dir / (std::string(name) + ".amp");
  json_path_ = options_.dir / (std::string(name) + ".json");
  fd_ = ::open(amp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + amp_path_.string() + ": " + std::strerror(errno));
  start_time_utc_ = utcNow();
  start_steady_ns_ = drivers::steadyNowNs();
  writeSidecar(false);
  if (!error_.empty()) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(error_);
  }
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
  ::close(fd_);
  fd_ = -1;
}

void Recorder::onFrame(const protocol::AmpFrame& frame) { queue_.push(frame); }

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
  protocol::AmpFrame f;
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

void Recorder::append(const protocol::AmpFrame& frame) {
  if (write_failed_) return;  // the file ends at the failure; later frames are not recorded
  std::uint8_t sample[kSampleBytes];
  for (int i = 0; i < protocol::kAg500ValuesPerFrame; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &frame.amp[i], 4);
    for (int b = 0; b < 4; ++b) sample[4 * i + b] = static_cast<std::uint8_t>(bits >> (8 * b));
  }
  pending_.insert(pending_.end(), sample, sample + kSampleBytes);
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
  // Keep the write buffer bounded between syncs (whole samples only, so the file always is).
  // pending_ and fd_ belong to the writer thread: no lock needed.
  if (pending_.size() >= 256 * kSampleBytes) flushPending();
}

void Recorder::flushPending() {
  if (pending_.empty() || write_failed_) return pending_.clear();
  std::size_t done = 0;
  const bool ok = writeAll(fd_, pending_.data(), pending_.size(), &done);
  const int err = errno;
  samples_on_disk_ += done / kSampleBytes;
  pending_.clear();
  if (ok) return;
  // Disk full, file size limit, I/O error: keep the whole samples that made it, cut a partly
  // written one off so that the file stays readable, and stop writing. The error names the
  // file and the cause.
  const std::string why = std::strerror(err);
  write_failed_ = true;
  const bool cut = ::ftruncate(fd_, static_cast<off_t>(samples_on_disk_ * kSampleBytes)) == 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.frames_written = samples_on_disk_;
    nlohmann::json kept = nlohmann::json::array();
    for (auto& g : gaps_)
      if (g["sample"].get<std::uint64_t>() < samples_on_disk_) kept.push_back(std::move(g));
    gaps_ = std::move(kept);
  }
  fail("write " + amp_path_.string() + ": " + why + "; recording stopped after " + std::to_string(samples_on_disk_) +
       " frames" + (cut ? "" : " (could not cut the partial sample off)"));
  std::fprintf(stderr, "emalive recorder: %s\n", error().c_str());
}

void Recorder::syncNow(bool complete) {
  flushPending();
  if (::fsync(fd_) != 0) fail("fsync " + amp_path_.string() + ": " + std::strerror(errno));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.frames_synced = stats_.frames_written;
    ++stats_.syncs;
  }
  writeSidecar(complete);
}

void Recorder::writeSidecar(bool complete) {
  std::function<drivers::SourceCounters()> provider;
  nlohmann::json j;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    provider = counters_provider_;
    j["format"] = "emalive-recording-1";
    j["amp_file"] = amp_path_.filename().string();
    j["source"] = options_.source;
    j["start_time_utc"] = start_time_utc_;
    j["rate_hz"] = options_.rate_hz;
    j["layout"] = {{"format", "AG500 amp"},
                   {"channels", protocol::kAg500Channels},
                   {"transmitters", protocol::kAg500Transmitters},
                   {"values_per_sample", protocol::kAg500ValuesPerFrame},
                   {"value_type", "float32 little-endian"},
                   {"index", "6 * channel + transmitter"}};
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
  bool ok = writeAll(fd, reinterpret_cast<const std::uint8_t*>(text.data()), text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok) return fail("write " + tmp.string() + ": " + std::strerror(errno));
  std::error_code ec;
  std::filesystem::rename(tmp, json_path_, ec);
  if (ec) fail("rename " + tmp.string() + ": " + ec.message());
}

}  // namespace emalive::server
