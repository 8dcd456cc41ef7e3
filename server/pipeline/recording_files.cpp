#include "server/pipeline/recording_files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "protocol/formats/ag50x_header.hpp"
#include "protocol/formats/frame_log.hpp"
#include "protocol/formats/sweep_header.hpp"

namespace emalive::server {
namespace {

void putFloat(std::vector<std::uint8_t>& out, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
}

void putRecord(std::vector<std::uint8_t>& out, const protocol::PosRecord& r) {
  for (float v : {r.x_mm, r.y_mm, r.z_mm, r.phi_deg, r.theta_deg, r.rms, r.extra}) putFloat(out, v);
}

std::string ag50xHeader(int channels, double rate_hz, protocol::SweepFormat format) {
  protocol::SweepHeader h;
  h.format = format;
  h.channels = channels;
  h.transmitters = format == protocol::SweepFormat::Ag50xAmp ? protocol::detail::kAg50xTransmitters : 0;
  h.rate_hz = rate_hz;
  return protocol::detail::ag50xHeaderBytes(h, format);
}

nlohmann::json floatLayout(const char* format, int channels, int values, const char* index) {
  return {{"format", format},
          {"channels", channels},
          {"values_per_sample", channels * values},
          {"value_type", "float32 little-endian"},
          {"index", index}};
}

}  // namespace

bool writeFully(int fd, const std::uint8_t* p, std::size_t n, std::size_t* done) {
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

std::string FrameShape::describe() const {
  std::string s = std::string(protocol::toString(kind)) + " of " + std::to_string(sensors) + " sensors";
  if (kind == protocol::FrameKind::Amplitudes) return s + " x " + std::to_string(transmitters) + " transmitters";
  if (transmitters > 0) s += " with " + std::to_string(sensors) + " x " + std::to_string(transmitters) + " amplitudes";
  if (head_poses) s += " and head-corrected poses";
  return s;
}

RecordingFiles::RecordingFiles(const std::filesystem::path& stem, const FrameShape& shape, double rate_hz)
    : shape_(shape) {
  if (shape.sensors < 1 || shape.sensors > protocol::kMaxSensors)
    throw std::runtime_error("cannot record " + shape.describe() + ": 1 to 24 sensors");
  const std::string base = stem.string();
  const bool ag500_amp = shape.sensors == protocol::kAg500Channels && shape.transmitters == protocol::kAg500Transmitters;
  File amp;
  if (shape.transmitters > 0) {
    amp.role = "amp";
    amp.path = base + ".amp";
    if (ag500_amp) {
      amp.sample_bytes = 4ull * protocol::kAg500ValuesPerFrame;
      amp.layout = {{"format", "AG500 amp"},
                    {"channels", protocol::kAg500Channels},
                    {"transmitters", protocol::kAg500Transmitters},
                    {"values_per_sample", protocol::kAg500ValuesPerFrame},
                    {"value_type", "float32 little-endian"},
                    {"index", "6 * channel + transmitter"}};
    } else if (shape.transmitters == protocol::detail::kAg50xTransmitters) {
      amp.sample_bytes = 4ull * shape.sensors * shape.transmitters;
      amp.layout = floatLayout("AG50x amp (V003)", shape.sensors, shape.transmitters, "9 * channel + transmitter");
      amp.layout["transmitters"] = shape.transmitters;
    } else {
      throw std::runtime_error("cannot record " + shape.describe() +
                               ": amplitudes are stored as AG500 .amp (12 x 6) or AG50x .amp (N x 9)");
    }
  }
  File pos;
  if (shape.kind == protocol::FrameKind::Poses) {
    pos.role = "pos";
    pos.path = base + ".pos";
    pos.sample_bytes = 4ull * shape.sensors * protocol::kPosValuesPerChannel;
    pos.layout = floatLayout("AG50x pos (V003)", shape.sensors, protocol::kPosValuesPerChannel,
                             "7 * channel + (x, y, z, phi, theta, rms, extra)");
    files_.push_back(std::move(pos));
    open(files_.back(), ag50xHeader(shape.sensors, rate_hz, protocol::SweepFormat::Ag50xPos));
  }
  if (!amp.role.empty()) {
    files_.push_back(std::move(amp));
    open(files_.back(), ag500_amp ? std::string() : ag50xHeader(shape.sensors, rate_hz, protocol::SweepFormat::Ag50xAmp));
  }
  if (shape.head_poses) {
    File head;
    head.role = "head_pos";
    head.path = base + ".head.pos";
    head.sample_bytes = 4ull * shape.sensors * protocol::kPosValuesPerChannel;
    head.layout = floatLayout("AG50x pos (V003): the device's head-corrected poses", shape.sensors,
                              protocol::kPosValuesPerChannel, "7 * channel + (x, y, z, phi, theta, rms, extra)");
    files_.push_back(std::move(head));
    open(files_.back(), ag50xHeader(shape.sensors, rate_hz, protocol::SweepFormat::Ag50xPos));
  }
  File log;
  log.role = "frames";
  log.path = base + ".frames";
  log.sample_bytes = protocol::frameLogRecordBytes(shape.sensors);
  log.layout = {{"format", "emalive frame log 1"}, {"record_bytes", log.sample_bytes}};
  files_.push_back(std::move(log));
  const std::vector<std::uint8_t> h = protocol::frameLogHeader(shape.sensors);
  open(files_.back(), std::string(h.begin(), h.end()));
}

RecordingFiles::~RecordingFiles() {
  for (File& f : files_)
    if (f.fd >= 0) ::close(f.fd);
}

void RecordingFiles::open(File& f, const std::string& header) {
  f.fd = ::open(f.path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (f.fd < 0) throw std::runtime_error("cannot create " + f.path.string() + ": " + std::strerror(errno));
  f.header_bytes = header.size();
  std::size_t done = 0;
  if (!writeFully(f.fd, reinterpret_cast<const std::uint8_t*>(header.data()), header.size(), &done))
    throw std::runtime_error("write " + f.path.string() + ": " + std::strerror(errno));
}

void RecordingFiles::append(const protocol::Frame& frame) {
  if (failed_) return;
  for (File& f : files_) {
    if (f.role == "amp") {
      const int n = frame.amplitudeCount();
      for (int i = 0; i < n; ++i) putFloat(f.pending, frame.amp[static_cast<std::size_t>(i)]);
    } else if (f.role == "pos") {
      for (int c = 0; c < shape_.sensors; ++c) putRecord(f.pending, frame.poses[static_cast<std::size_t>(c)].record);
    } else if (f.role == "head_pos") {
      for (int c = 0; c < shape_.sensors; ++c) putRecord(f.pending, frame.head_poses[static_cast<std::size_t>(c)]);
    } else {
      protocol::appendFrameLogRecord(frame, shape_.sensors, f.pending);
    }
  }
  ++pending_samples_;
}

std::string RecordingFiles::flush() {
  if (failed_ || pending_samples_ == 0) {
    for (File& f : files_) f.pending.clear();
    pending_samples_ = 0;
    return {};
  }
  std::string error;
  std::uint64_t whole = samples_on_disk_ + pending_samples_;
  for (File& f : files_) {
    std::size_t done = 0;
    if (!writeFully(f.fd, f.pending.data(), f.pending.size(), &done) && error.empty()) {
      error = "write " + f.path.string() + ": " + std::strerror(errno);
      whole = std::min<std::uint64_t>(whole, samples_on_disk_ + done / f.sample_bytes);
    }
    f.pending.clear();
  }
  pending_samples_ = 0;
  if (error.empty()) {
    samples_on_disk_ = whole;
    return {};
  }
  // Disk full, file size limit, I/O error: keep the samples every file holds, cut the rest off
  // so that the files stay readable and agree, and write nothing more.
  failed_ = true;
  samples_on_disk_ = whole;
  bool cut = true;
  for (File& f : files_)
    cut = ::ftruncate(f.fd, static_cast<off_t>(f.header_bytes + whole * f.sample_bytes)) == 0 && cut;
  return error + (cut ? "" : " (could not cut the partial sample off)");
}

std::string RecordingFiles::sync() {
  for (File& f : files_)
    if (::fsync(f.fd) != 0) return "fsync " + f.path.string() + ": " + std::strerror(errno);
  return {};
}

nlohmann::json RecordingFiles::describe() const {
  nlohmann::json files = nlohmann::json::object(), layouts = nlohmann::json::object();
  for (const File& f : files_) {
    files[f.role] = f.path.filename().string();
    layouts[f.role] = f.layout;
  }
  return {{"files", files}, {"layouts", layouts}, {"shape", shape_.describe()}};
}

}  // namespace emalive::server
