#pragma once
// Base of the sources that make their own frames at a nominal rate (replay, synth): one thread
// that asks produce() for the next frame and emits it when the Pacer says it is due, on an
// injectable Clock. Pause, speed and seek (PlaybackControl) re-anchor the schedule.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "drivers/clock.hpp"
#include "drivers/pacer.hpp"
#include "drivers/source_base.hpp"

namespace emalive::drivers {

class PacedSource : public SourceBase, public PlaybackControl {
 public:
  // speed 0 = as fast as possible. clock null = SteadyClock.
  PacedSource(double rate_hz, double speed, std::shared_ptr<Clock> clock);
  ~PacedSource() override;  // derived classes call stop() in their own destructor

  void start(FrameSink& sink) override;
  void stop() override;
  double rateHz() const override { return rate_hz_; }
  bool finished() const override { return finished_.load(); }

  void setSpeed(double factor) override;
  void pause(bool paused) override;
  void seek(double seconds) override;

 protected:
  // Source thread: fills the next frame (amp, valid_mask, seq, t_device_s) and returns true, or
  // returns false at the end of the stream. Exceptions become state Error with their message.
  virtual bool produce(protocol::Frame& frame) = 0;
  // Source thread: moves to a position (seconds from the start). Default: not seekable.
  virtual void doSeek(double /*seconds*/) {}

 private:
  void run();

  const double rate_hz_;
  std::shared_ptr<Clock> clock_;
  Pacer pacer_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  std::mutex cmd_mutex_;  // guards the pending commands below
  bool cmd_changed_ = false;
  bool cmd_paused_ = false;
  std::optional<double> cmd_speed_;
  std::optional<double> cmd_seek_s_;
};

}  // namespace emalive::drivers
