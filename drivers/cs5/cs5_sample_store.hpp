#pragma once
// The played side of the cs5 fake device: a FrameSink for the played source that keeps the
// latest sample as the snapshot cs5recorder would answer `data` with, and the schedule of the
// faults. The source's thread writes, the network thread reads; everything under one mutex.
//
//   - layout: the fixed one, else chosen from the first frame (cs5LayoutForFrame) and kept;
//   - counter = frame.seq + the values skipped by counter jumps so far (31 bits);
//   - "every_s" faults fall due once per that many played frames at the source's rate (so they
//     are reproducible); the frame-level ones (counter jump, missing tool) apply to the sample,
//     the reply-level ones are taken by the next `data` poll of any client (takeFault).
#include <array>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <random>

#include "drivers/fake/fake_device_server.hpp"
#include "drivers/frame_source.hpp"
#include "protocol/device/cs5_snapshot.hpp"

namespace emalive::drivers {

// The layout a device playing this frame would have: 12 x 6 amplitudes -> ag500; anything else
// (poses, N x 9 amplitudes) -> the smallest AG501 layout holding its sensors.
protocol::Cs5Layout cs5LayoutForFrame(const protocol::Frame& frame);

// The snapshot of a frame in a layout (counter and sweep left 0): dataS = the frame's amplitudes
// when its T is the layout's, else zeros; pos = the frame's poses when `poses_known` (NaN
// otherwise and for sensors the frame does not have); 24 channels: head = the frame's
// head_poses if it has them, else pos; ampOK = channels with finite amplitudes, posOK = finite
// positions, SensIsRef 0, TaxDist 0.
protocol::Cs5Snapshot cs5SnapshotFromFrame(const protocol::Frame& frame, protocol::Cs5Layout layout, bool poses_known);

class Cs5SampleStore : public FrameSink {
 public:
  // Reply-level faults, taken one at a time by polls.
  enum class Fault { DropConnection, Stall, Truncate, Oversize, WrongSize, CounterRepeat };
  static constexpr int kFaults = 6;

  // rate_hz: the played source's rate (for the "every_s" faults); solve_poses may be empty.
  Cs5SampleStore(std::optional<protocol::Cs5Layout> fixed_layout,
                 std::function<void(protocol::Frame&)> solve_poses, const FakeDeviceFaults& faults,
                 double rate_hz);

  void onFrame(const protocol::Frame& frame) override;  // the played source's thread
  void onStatus(const SourceStatus&) override {}

  // The latest sample (null before the first frame).
  std::shared_ptr<const protocol::Cs5Snapshot> latest() const;
  // The sample to answer a client's poll with: the oldest one played after the one with index
  // `after` (the client's last) if any is still kept, else the latest (a repeat); a client's
  // first poll (after = 0) gets the latest, as from the device.
  // Its index (1 = the first played frame) in *index. Null before the first frame.
  // Why not always the latest, as cs5recorder does: the played source may release frames in a
  // burst after a late wake-up of its thread (a loaded machine), which the device's own sampling
  // never does; serving them in order lets a client that polls above the rate miss nothing, as
  // on a quiet machine with the real device. Skipped samples are injected as counter jumps.
  std::shared_ptr<const protocol::Cs5Snapshot> nextFor(std::uint64_t after, std::uint64_t* index) const;
  // The layout, once known (fixed, or from the first frame).
  std::optional<protocol::Cs5Layout> layout() const;
  // True (once) when that fault is due: the caller applies it.
  bool takeFault(Fault fault);
  // Called once, on the source's thread, after the first sample is stored.
  void setOnFirstSample(std::function<void()> callback);

  struct PlayStats {
    std::uint64_t frames_played = 0, missing_items = 0, counter_jumps = 0, frames_skipped_by_jumps = 0;
  };
  PlayStats playStats() const;

 private:
  mutable std::mutex mutex_;
  std::optional<protocol::Cs5Layout> layout_;
  std::function<void(protocol::Frame&)> solve_poses_;
  FakeDeviceFaults faults_;
  std::array<std::uint64_t, kFaults> every_frames_{};  // 0 = off
  std::uint64_t jump_every_frames_ = 0;
  std::array<bool, kFaults> due_{};
  std::uint64_t jumps_ = 0;
  PlayStats stats_;
  std::shared_ptr<const protocol::Cs5Snapshot> latest_;
  // The most recent samples with their indices, oldest first (kRecent at most: 0.25 s at 250 Hz).
  static constexpr std::size_t kRecent = 64;
  std::deque<std::pair<std::uint64_t, std::shared_ptr<const protocol::Cs5Snapshot>>> recent_;
  std::function<void()> on_first_;
  std::mt19937_64 rng_;
};

}  // namespace emalive::drivers
