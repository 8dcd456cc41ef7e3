#include "server/daemon/template_player.hpp"

#include <cmath>
#include <stdexcept>

#include "protocol/formats/amp_stream.hpp"
#include "protocol/formats/format_detect.hpp"
#include "protocol/formats/pos_stream.hpp"

namespace emalive::server {
namespace {

constexpr double kMaxSeconds = 600.0;

void checkChannels(const std::string& file, int channels, const core::SensorLayout& layout) {
  if (channels != layout.channelCount())
    throw std::runtime_error(file + ": " + std::to_string(channels) + " channels, but layout " + layout.name + " has " +
                             std::to_string(layout.channelCount()) + " (a template is a recording of the same layout)");
}

}  // namespace

TemplatePlayer::TemplatePlayer(const std::string& file, const core::SensorLayout& layout, PipelineOptions o, bool loop)
    : file_(file), loop_(loop) {
  const protocol::SweepFormat format = protocol::detectFormat(file);
  o.live_palate = false;
  o.debug_delay_us = 0;
  if (format == protocol::SweepFormat::Ag500Amp) {
    protocol::AmpReadOptions ao;
    ao.allow_non_finite = true;  // a failed channel: no pose, as live
    protocol::AmpStreamReader reader(file, format, ao);
    const protocol::SweepHeader& h = reader.header();
    checkChannels(file, h.channels, layout);
    rate_hz_ = h.rate_hz;
    protocol::Frame f;  // the AG500's 12 x 6 amplitude frame
    while (double(frames_.size()) < kMaxSeconds * rate_hz_ && reader.next(f.amp.data())) frames_.push_back(f);
    o.solve = true;
    o.solver.sample_rate_hz = rate_hz_;
  } else if (protocol::isAmplitudeFormat(format)) {
    throw std::runtime_error(file + ": AG501 amplitudes cannot be solved here (our solver models the AG500); give its .pos");
  } else {
    protocol::PosStreamReader reader(file, format);
    const protocol::SweepHeader& h = reader.header();
    checkChannels(file, h.channels, layout);
    rate_hz_ = h.rate_hz;
    std::vector<protocol::PosRecord> rec(static_cast<std::size_t>(h.channels));
    while (double(frames_.size()) < kMaxSeconds * rate_hz_ && reader.next(rec.data())) {
      protocol::Frame f = protocol::Frame::posesFrame(h.channels);
      for (int c = 0; c < h.channels; ++c) {
        f.poses[static_cast<std::size_t>(c)].record = rec[static_cast<std::size_t>(c)];
        if (std::isfinite(rec[static_cast<std::size_t>(c)].x_mm)) f.valid_mask |= 1u << c;
      }
      frames_.push_back(f);
    }
    o.solve = false;
  }
  if (frames_.empty()) throw std::runtime_error(file + ": no samples");
  for (std::size_t k = 0; k < frames_.size(); ++k) {
    frames_[k].seq = k;
    frames_[k].t_device_s = double(k) / rate_hz_;
  }
  pipeline_ = std::make_unique<StagePipeline>(layout, o);
}

bool TemplatePlayer::step(double t_s, PipelineFrame& out) {
  const auto n = static_cast<long long>(frames_.size());
  // The small bias keeps a time that is k periods up to rounding (24/200 - 23/200 = 0.00499..)
  // on sample k.
  long long k = static_cast<long long>(std::floor(std::max(0.0, t_s) * rate_hz_ + 1e-6));
  const int loops = static_cast<int>(k / n);
  k = loop_ ? k % n : std::min(k, n - 1);
  if (static_cast<std::size_t>(k) == last_ && loops == loops_) return false;
  last_ = static_cast<std::size_t>(k);
  loops_ = loop_ ? loops : 0;
  pipeline_->process(frames_[last_], out);
  return true;
}

}  // namespace emalive::server
