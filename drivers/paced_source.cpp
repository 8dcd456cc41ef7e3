#include "drivers/paced_source.hpp"

#include <exception>

namespace emalive::drivers {

PacedSource::PacedSource(double rate_hz, double speed, std::shared_ptr<Clock> clock)
    : rate_hz_(rate_hz),
      clock_(clock ? std::move(clock) : std::make_shared<SteadyClock>()),
      pacer_(rate_hz, speed) {}

PacedSource::~PacedSource() { stop(); }

void PacedSource::start(FrameSink& sink) {
  sink_ = &sink;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void PacedSource::stop() {
  stop_ = true;
  clock_->wake();
  if (thread_.joinable()) thread_.join();
}

void PacedSource::setSpeed(double factor) {
  {
    std::lock_guard<std::mutex> lock(cmd_mutex_);
    cmd_speed_ = factor < 0.0 ? 0.0 : factor;
    cmd_changed_ = true;
  }
  clock_->wake();
}

void PacedSource::pause(bool paused) {
  {
    std::lock_guard<std::mutex> lock(cmd_mutex_);
    cmd_paused_ = paused;
    cmd_changed_ = true;
  }
  clock_->wake();
}

void PacedSource::seek(double seconds) {
  {
    std::lock_guard<std::mutex> lock(cmd_mutex_);
    cmd_seek_s_ = seconds < 0.0 ? 0.0 : seconds;
    cmd_changed_ = true;
  }
  clock_->wake();
}

void PacedSource::run() {
  try {
    std::uint64_t k = 0;  // frames emitted
    bool paused = false;
    bool have_frame = false;
    protocol::Frame frame;
    pacer_.anchor(clock_->nowNs(), 0);
    while (!stop_) {
      {
        std::lock_guard<std::mutex> lock(cmd_mutex_);
        if (cmd_changed_) {
          if (cmd_seek_s_) {
            doSeek(*cmd_seek_s_);
            have_frame = false;
          }
          if (cmd_speed_) pacer_.setSpeed(*cmd_speed_);
          paused = cmd_paused_;
          cmd_seek_s_.reset();
          cmd_speed_.reset();
          cmd_changed_ = false;
          pacer_.anchor(clock_->nowNs(), k);
        }
      }
      if (paused) {
        setStatus(SourceState::Stalled, "paused");
        clock_->sleepUntil(clock_->nowNs() + 100'000'000);  // woken by the next command
        continue;
      }
      if (!have_frame) {
        if (!produce(frame)) {
          finished_ = true;
          setStatus(SourceState::Disconnected, "end of stream");
          return;
        }
        have_frame = true;
      }
      if (!pacer_.unpaced()) {
        std::int64_t due = pacer_.dueNs(k);
        if (clock_->nowNs() < due && !clock_->sleepUntil(due)) continue;  // woken: recheck
      }
      frame.t_received_ns = clock_->nowNs();
      deliver(frame);
      have_frame = false;
      ++k;
    }
  } catch (const std::exception& e) {
    setStatus(SourceState::Error, e.what());
  } catch (...) {
    setStatus(SourceState::Error, "unknown exception in the source thread");
  }
}

}  // namespace emalive::drivers
