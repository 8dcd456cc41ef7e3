// `emalive record`: records any frame source losslessly to the sweep files of the field (AG500 /
// AG50x .amp for amplitudes, AG50x .pos for device poses) with the frame log and a JSON sidecar,
// through server::Recorder (own writer thread, bounded queue, fsync every second and on stop).
// Runs until --seconds, --frames, the end of a finite source, or SIGINT/SIGTERM.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <iostream>
#include <thread>

#include "drivers/clock.hpp"
#include "drivers/frame_source.hpp"
#include "drivers/source_uri.hpp"
#include "server/cli/cli_source.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/stop_signals.hpp"
#include "server/daemon/sim_generator.hpp"
#include "server/log/log.hpp"
#include "server/pipeline/recorder.hpp"

namespace emalive::cli {
namespace {

struct RecordArgs {
  std::string source;
  std::string out;
  double seconds = 0;
  std::uint64_t frames = 0;
  std::size_t queue = 2000;
  int sync_ms = 1000;
};

// Passes the first `limit` frames (all if 0) on to the recorder; status always.
struct LimitSink : drivers::FrameSink {
  LimitSink(drivers::FrameSink& next, std::uint64_t limit) : next_(next), limit_(limit) {}
  void onFrame(const protocol::Frame& f) override {
    if (limit_ != 0 && passed_.load() >= limit_) return;
    next_.onFrame(f);
    passed_.fetch_add(1);
  }
  void onStatus(const drivers::SourceStatus& s) override {
    next_.onStatus(s);
    // A flapping device (a corrupted link: connecting, streaming, connecting, ...) changes state
    // at up to the frame rate: one line a second at most, with the count of the others.
    static logging::RateLimited limit(1.0);
    limit.logf(logging::Level::Info, "record: source %s%s", drivers::toString(s.state),
               s.reason.empty() ? "" : (": " + s.reason).c_str());
  }
  bool full() const { return limit_ != 0 && passed_.load() >= limit_; }
  drivers::FrameSink& next_;
  std::uint64_t limit_;
  std::atomic<std::uint64_t> passed_{0};
};

void runRecord(const RecordArgs& a) {
  if (a.seconds < 0) throw UsageError("--seconds must be >= 0");
  if (a.queue == 0) throw UsageError("--queue must be > 0");
  if (a.sync_ms <= 0) throw UsageError("--sync-ms must be > 0");
  std::unique_ptr<server::BuiltinSession> builtin;
  std::unique_ptr<drivers::FrameSource> source = openCliSource(a.source, builtin);
  server::RecorderOptions ro;
  ro.dir = a.out;
  ro.source = a.source;
  ro.rate_hz = source->rateHz() > 0 ? source->rateHz() : protocol::kAg500RateHz;
  ro.shape = server::Recorder::shapeOf(*source);
  ro.queue_frames = a.queue;
  ro.sync_interval = std::chrono::milliseconds(a.sync_ms);
  server::Recorder recorder(ro);
  drivers::FrameSource* src = source.get();
  recorder.setCountersProvider([src] { return src->counters(); });
  recorder.setRateProvider([src] { return src->rateHz(); });
  try {
    recorder.start();
  } catch (const std::runtime_error& e) {
    throw DataError(e.what());
  }
  std::cerr << "emalive record: recording " << a.source << " to " << recorder.dataPath().string() << "\n";

  const StopSignals stop;

  LimitSink sink(recorder, a.frames);
  source->start(sink);
  const std::int64_t end_ns =
      a.seconds > 0 ? drivers::steadyNowNs() + static_cast<std::int64_t>(a.seconds * 1e9) : 0;
  while (!stop.requested() && !sink.full() && !source->finished() &&
         source->status().state != drivers::SourceState::Error &&
         (end_ns == 0 || drivers::steadyNowNs() < end_ns))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  source->stop();
  recorder.stop();

  server::RecorderStats st = recorder.stats();
  drivers::SourceCounters c = source->counters();
  std::cerr << "emalive record: " << st.frames_written << " frames in " << recorder.dataPath().string()
            << " (dropped by the queue " << st.frames_dropped << ", gaps " << st.gaps
            << "; source: gaps " << c.gaps << " (" << c.missing_frames << " frames), repeats " << c.repeats
            << ", decode errors " << c.decode_errors << ", crc errors " << c.crc_errors << ", resyncs " << c.resyncs
            << ", reconnects " << c.reconnects << ")\n";
  if (!recorder.error().empty()) throw DataError(recorder.error());
  drivers::SourceStatus status = source->status();
  if (status.state == drivers::SourceState::Error) throw DataError("source failed: " + status.reason);
}

}  // namespace

void addRecordCommand(CLI::App& app) {
  auto args = std::make_shared<RecordArgs>();
  CLI::App* sub = app.add_subcommand(
      "record",
      "record a frame source losslessly: amplitudes to .amp, device poses to AG50x .pos (DIR/0001.*), with the "
      "frame log (0001.frames) and a JSON sidecar");
  sub->add_option("--source", args->source,
                  "source URI: cs5:HOST[:PORT][?...], rtc3d:HOST[:PORT][?...], replay:FILE.amp|FILE.pos[?speed=1&loop=0&start=S], "
                  "serial:/dev/ttyUSB0[?baud=N], usb:VID:PID[?serial=S], synth:[seed=N&noise=X]")
      ->required();
  sub->add_option("--out", args->out, "output folder (created if missing)")->required();
  sub->add_option("--seconds", args->seconds, "stop after N seconds (default: until SIGINT/SIGTERM)");
  sub->add_option("--frames", args->frames, "stop after N frames");
  sub->add_option("--queue", args->queue, "frames the recorder queue holds before dropping")->capture_default_str();
  sub->add_option("--sync-ms", args->sync_ms, "flush and fsync interval")->capture_default_str();
  sub->callback([args] { runRecord(*args); });
}

}  // namespace emalive::cli
