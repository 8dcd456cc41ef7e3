#include "drivers/replay/replay_source.hpp"

#include <cmath>
#include <filesystem>

#include "protocol/format_error.hpp"

namespace emalive::drivers {
namespace {

using protocol::FormatError;

std::unique_ptr<protocol::SweepRandomReader> openFile(const std::string& path) {
  auto f = std::make_unique<protocol::SweepRandomReader>(path);
  if (f->header().channels > protocol::kMaxSensors)
    throw FormatError::inFile(path, "at most " + std::to_string(protocol::kMaxSensors) + " channels",
                              std::to_string(f->header().channels));
  return f;
}

std::string describe(const protocol::SweepHeader& h) {
  return std::to_string(h.channels) + " sensors" +
         (isAmplitudeFormat(h.format) ? " x " + std::to_string(h.transmitters) + " transmitters" : ", poses") +
         " (" + formatName(h.format) + ")";
}

}  // namespace

double ReplaySource::chooseRate(const ReplayOptions& options, const protocol::SweepHeader& header) {
  if (options.rate_hz > 0.0) return options.rate_hz;
  if (header.format == protocol::SweepFormat::Ag50xAmp || header.format == protocol::SweepFormat::Ag50xPos)
    if (header.rate_hz > 0.0) return header.rate_hz;
  return protocol::kAg500RateHz;
}

ReplaySource::ReplaySource(const ReplayOptions& options, std::shared_ptr<Clock> clock)
    : ReplaySource(options, openFile(options.path), std::move(clock)) {}

ReplaySource::ReplaySource(const ReplayOptions& options, std::unique_ptr<protocol::SweepRandomReader> file,
                           std::shared_ptr<Clock> clock)
    : PacedSource(chooseRate(options, file->header()), options.speed, std::move(clock)),
      options_(options),
      file_(std::move(file)),
      kind_(file_->isAmplitudes() ? protocol::FrameKind::Amplitudes : protocol::FrameKind::Poses),
      samples_(file_->samples()),
      seq_span_(samples_),
      values_(static_cast<std::size_t>(file_->valuesPerSample())) {
  const std::filesystem::path log_path = std::filesystem::path(options.path).replace_extension(".frames");
  std::error_code ec;
  if (std::filesystem::exists(log_path, ec)) {
    log_ = std::make_unique<protocol::FrameLogReader>(log_path.string());
    if (log_->records() != samples_ || log_->sensors() != file_->header().channels)
      throw FormatError::inFile(log_path.string(),
                                "a frame log of " + std::to_string(samples_) + " records for " +
                                    std::to_string(file_->header().channels) + " sensors (the sweep's)",
                                std::to_string(log_->records()) + " records for " + std::to_string(log_->sensors()) + " sensors");
    if (samples_ > 0) {
      protocol::FrameLogRecord first, last;
      protocol::Frame scratch;
      log_->read(0, first, scratch);
      log_->read(samples_ - 1, last, scratch);
      if (last.seq >= first.seq) seq_span_ = last.seq - first.seq + 1;
    }
  }
  SourceDevice d;
  d.model = "replay";
  d.layout = describe(file_->header());
  d.frames = protocol::toString(kind_);
  d.sensors = file_->header().channels;
  d.transmitters = file_->isAmplitudes() ? file_->header().transmitters : 0;
  d.nominal_rate_hz = rateHz();
  d.labels = file_->header().channel_names;
  setDevice(std::move(d));
  doSeek(options.start_s);
}

ReplaySource::~ReplaySource() { stop(); }

void ReplaySource::fillFromSample(protocol::Frame& frame) {
  const protocol::SweepHeader& h = file_->header();
  const int n = h.channels;
  const std::uint32_t all = protocol::lowBits(n);
  if (kind_ == protocol::FrameKind::Amplitudes) {
    const int t_count = h.transmitters;
    frame = protocol::Frame();
    frame.sensors = static_cast<std::uint8_t>(n);
    frame.transmitters = static_cast<std::uint8_t>(t_count);
    frame.valid_mask = 0;
    for (int c = 0; c < n; ++c) {
      bool valid = true;
      for (int t = 0; t < t_count; ++t) {
        const float v = values_[static_cast<std::size_t>(c * t_count + t)];
        frame.at(c, t) = v;
        valid = valid && std::isfinite(v);
      }
      if (valid) frame.valid_mask |= 1u << c;
    }
  } else {
    frame = protocol::Frame::posesFrame(n);
    for (int c = 0; c < n; ++c) {
      protocol::PosRecord& r = frame.poses[static_cast<std::size_t>(c)].record;
      const float* v = &values_[static_cast<std::size_t>(c * protocol::kPosValuesPerChannel)];
      r = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
      if (std::isfinite(r.x_mm) && std::isfinite(r.y_mm) && std::isfinite(r.z_mm)) frame.valid_mask |= 1u << c;
    }
  }
  frame.valid_mask &= all;
}

bool ReplaySource::produce(protocol::Frame& frame) {
  if (index_ >= samples_) {
    if (!options_.loop || samples_ == 0) return false;
    index_ = 0;
    ++loops_;
  }
  file_->read(index_, values_.data());
  fillFromSample(frame);
  const double duration_s = static_cast<double>(samples_) / rateHz();
  if (log_) {
    protocol::FrameLogRecord rec;
    log_->read(index_, rec, frame);
    frame.seq = rec.seq + loops_ * seq_span_;
    frame.t_device_s = rec.t_device_s + static_cast<double>(loops_) * duration_s;
    frame.device = rec.device;
    frame.valid_mask = rec.valid_mask;
  } else {
    frame.seq = loops_ * samples_ + index_;
    frame.t_device_s = static_cast<double>(frame.seq) / rateHz();
  }
  ++index_;
  return true;
}

void ReplaySource::doSeek(double seconds) {
  double at = std::llround(seconds * rateHz());
  index_ = at >= static_cast<double>(samples_) ? samples_ : static_cast<std::uint64_t>(at);
}

}  // namespace emalive::drivers
