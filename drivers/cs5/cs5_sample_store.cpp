#include "drivers/cs5/cs5_sample_store.hpp"

#include <cmath>
#include <limits>

namespace emalive::drivers {

using protocol::Cs5Layout;
using protocol::Cs5Snapshot;
using protocol::Frame;
using protocol::PosRecord;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr PosRecord kNoPose{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};

bool finitePosition(const PosRecord& r) { return std::isfinite(r.x_mm) && std::isfinite(r.y_mm) && std::isfinite(r.z_mm); }

std::uint64_t everyFrames(double every_s, double rate_hz) {
  if (!(every_s > 0)) return 0;
  return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(every_s * rate_hz)));
}

}  // namespace

Cs5Layout cs5LayoutForFrame(const Frame& frame) {
  if (frame.isAg500Amplitudes()) return Cs5Layout::Ag500;
  if (frame.sensors <= 12) return Cs5Layout::Ag501x12;
  if (frame.sensors <= 16) return Cs5Layout::Ag501x16;
  return Cs5Layout::Ag501x24;
}

Cs5Snapshot cs5SnapshotFromFrame(const Frame& frame, Cs5Layout layout, bool poses_known) {
  Cs5Snapshot s;
  s.layout = layout;
  const protocol::Cs5LayoutInfo& l = s.info();
  const int n = l.sensors, t = l.transmitters;
  const int n_in = std::min<int>(frame.sensors, n);
  const bool amps = frame.hasAmplitudes() && frame.transmitters == t;
  std::uint32_t amp_ok = 0, pos_ok = 0;
  for (int c = 0; c < n; ++c) {
    const auto ci = static_cast<std::size_t>(c);
    bool finite = amps && c < n_in;
    for (int k = 0; k < t; ++k) {
      const float v = amps && c < n_in ? frame.at(c, k) : 0.0f;
      s.data_s[static_cast<std::size_t>(t * c + k)] = v;
      finite = finite && std::isfinite(v);
    }
    if (finite) amp_ok |= 1u << c;
    s.pos[ci] = poses_known && c < n_in ? frame.poses[ci].record : kNoPose;
    if (finitePosition(s.pos[ci])) pos_ok |= 1u << c;
    if (l.head_block) s.head[ci] = frame.has_head_poses && c < n_in ? frame.head_poses[ci] : s.pos[ci];
  }
  if (l.head_block) {
    s.setTaxDist(0.0f);
    s.setAmpOk(amp_ok);
    s.setPosOk(pos_ok);
    s.setSensIsRef(0);
  }
  return s;
}

Cs5SampleStore::Cs5SampleStore(std::optional<Cs5Layout> fixed_layout, std::function<void(Frame&)> solve_poses,
                               const FakeDeviceFaults& faults, double rate_hz)
    : layout_(fixed_layout), solve_poses_(std::move(solve_poses)), faults_(faults), rng_(faults.seed) {
  const double rate = rate_hz > 0 ? rate_hz : protocol::kAg500RateHz;
  every_frames_[static_cast<std::size_t>(Fault::DropConnection)] = everyFrames(faults.drop_connection_every_s, rate);
  every_frames_[static_cast<std::size_t>(Fault::Stall)] = faults.stall_ms > 0 ? everyFrames(faults.stall_every_s, rate) : 0;
  every_frames_[static_cast<std::size_t>(Fault::Truncate)] = everyFrames(faults.truncate_every_s, rate);
  every_frames_[static_cast<std::size_t>(Fault::Oversize)] = everyFrames(faults.oversize_every_s, rate);
  every_frames_[static_cast<std::size_t>(Fault::WrongSize)] = everyFrames(faults.wrong_size_every_s, rate);
  every_frames_[static_cast<std::size_t>(Fault::CounterRepeat)] = everyFrames(faults.counter_repeat_every_s, rate);
  jump_every_frames_ = faults.counter_jump > 0 ? everyFrames(faults.counter_jump_every_s, rate) : 0;
}

void Cs5SampleStore::onFrame(const Frame& frame) {
  // The device's own solution of AG500 amplitudes, outside the lock (it may be slow).
  Frame solved;
  bool poses_known = frame.kind == protocol::FrameKind::Poses;
  if (!poses_known && frame.isAg500Amplitudes() && solve_poses_) {
    solved = frame;
    for (auto& p : solved.poses) p.record = kNoPose;
    solve_poses_(solved);
    poses_known = true;
  }
  const Frame& source = poses_known && frame.kind != protocol::FrameKind::Poses ? solved : frame;
  std::function<void()> first;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!layout_) layout_ = cs5LayoutForFrame(frame);
    auto s = std::make_shared<Cs5Snapshot>(cs5SnapshotFromFrame(source, *layout_, poses_known));
    const std::uint64_t k = ++stats_.frames_played;
    for (int f = 0; f < kFaults; ++f)
      if (every_frames_[static_cast<std::size_t>(f)] && k % every_frames_[static_cast<std::size_t>(f)] == 0)
        due_[static_cast<std::size_t>(f)] = true;
    if (jump_every_frames_ && k % jump_every_frames_ == 0) {
      jumps_ += static_cast<std::uint64_t>(faults_.counter_jump);
      ++stats_.counter_jumps;
      stats_.frames_skipped_by_jumps += static_cast<std::uint64_t>(faults_.counter_jump);
    }
    if (faults_.missing_tool_p > 0) {
      std::uniform_real_distribution<double> u01(0.0, 1.0);
      const protocol::Cs5LayoutInfo& l = s->info();
      std::uint32_t pos_ok = s->posOk();
      for (int c = 0; c < l.sensors; ++c) {
        if (u01(rng_) >= faults_.missing_tool_p) continue;
        s->pos[static_cast<std::size_t>(c)] = kNoPose;
        if (l.head_block) s->head[static_cast<std::size_t>(c)] = kNoPose;
        pos_ok &= ~(1u << c);
        ++stats_.missing_items;
      }
      if (l.head_block) s->setPosOk(pos_ok);
    }
    s->counter = static_cast<std::uint32_t>((frame.seq + jumps_) & protocol::kCs5CounterMask);
    const bool was_empty = latest_ == nullptr;
    latest_ = std::move(s);
    recent_.emplace_back(k, latest_);
    if (recent_.size() > kRecent) recent_.pop_front();
    if (was_empty) first = on_first_;
  }
  if (first) first();
}

std::shared_ptr<const Cs5Snapshot> Cs5SampleStore::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::shared_ptr<const Cs5Snapshot> Cs5SampleStore::nextFor(std::uint64_t after, std::uint64_t* index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [k, s] : recent_)
    if (after != 0 && k > after) {
      *index = k;
      return s;
    }
  *index = recent_.empty() ? 0 : recent_.back().first;
  return latest_;
}

std::optional<Cs5Layout> Cs5SampleStore::layout() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return layout_;
}

bool Cs5SampleStore::takeFault(Fault fault) {
  std::lock_guard<std::mutex> lock(mutex_);
  bool& due = due_[static_cast<std::size_t>(fault)];
  const bool was = due;
  due = false;
  return was;
}

void Cs5SampleStore::setOnFirstSample(std::function<void()> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_first_ = std::move(callback);
}

Cs5SampleStore::PlayStats Cs5SampleStore::playStats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

}  // namespace emalive::drivers
