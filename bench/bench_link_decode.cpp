// Device-link decode path: decoder throughput (frames/s, MB/s) on clean and corrupted streams,
// bytes-in to frame-out latency of the decoder alone, and of the whole serial path through a
// kernel PTY (write on the master -> SerialSource -> sink callback).
//   build-*/bench/bench_link_decode [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>

#include "drivers/clock.hpp"
#include "drivers/serial/serial_source.hpp"
#include "protocol/link/link_decoder.hpp"
#include "protocol/link/link_encoder.hpp"

namespace {

using namespace emalive;

protocol::Frame frameFor(std::uint64_t seq) {
  protocol::Frame f;
  f.seq = seq;
  f.t_device_s = static_cast<double>(seq) / 200.0;
  for (int i = 0; i < 72; ++i) f.amp[i] = static_cast<float>(seq) * 0.001f + static_cast<float>(i);
  return f;
}

std::vector<std::uint8_t> stream(std::size_t frames, double corrupt_rate) {
  std::vector<std::uint8_t> out;
  for (std::size_t s = 0; s < frames; ++s) protocol::link::appendFrame(frameFor(s), out);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  if (corrupt_rate > 0)
    for (auto& b : out)
      if (u(rng) < corrupt_rate) b = static_cast<std::uint8_t>(rng());
  return out;
}

// Throughput: a long stream fed in reads of state.range(0) bytes.
void BM_DecodeStream(benchmark::State& state, double corrupt_rate) {
  const std::vector<std::uint8_t> bytes = stream(10000, corrupt_rate);
  const std::size_t chunk = static_cast<std::size_t>(state.range(0));
  std::uint64_t frames = 0;
  for (auto _ : state) {
    protocol::link::LinkDecoder d;
    for (std::size_t at = 0; at < bytes.size(); at += chunk)
      d.feed(bytes.data() + at, std::min(chunk, bytes.size() - at), 0,
             [&](const protocol::Frame& f) { benchmark::DoNotOptimize(f.amp[0]); ++frames; });
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK_CAPTURE(BM_DecodeStream, clean, 0.0)->Arg(64)->Arg(4096);
BENCHMARK_CAPTURE(BM_DecodeStream, corrupt_1pct, 0.01)->Arg(4096);

// Decoder latency: the time from handing it the read that completes a frame to the callback.
void BM_DecodeOneFrameLatency(benchmark::State& state) {
  std::vector<protocol::link::EncodedFrame> frames;
  for (std::uint64_t s = 0; s < 1024; ++s) frames.push_back(protocol::link::encodeFrame(frameFor(s)));
  protocol::link::LinkDecoder d;
  std::size_t k = 0;
  for (auto _ : state) {
    const protocol::link::EncodedFrame& b = frames[k++ % frames.size()];
    d.feed(b.data(), b.size(), 0, [&](const protocol::Frame& f) { benchmark::DoNotOptimize(f.seq); });
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeOneFrameLatency);

void BM_EncodeFrame(benchmark::State& state) {
  protocol::Frame f = frameFor(1);
  for (auto _ : state) {
    protocol::link::EncodedFrame b = protocol::link::encodeFrame(f);
    benchmark::DoNotOptimize(b[315]);
    ++f.seq;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeFrame);

// The whole serial path: one frame written to a PTY master, delivered by SerialSource (Asio
// read, decode, sink). Reports the mean and the worst of write -> onFrame, in microseconds.
struct LatencySink : drivers::FrameSink {
  std::atomic<std::int64_t> received_ns{0};
  void onFrame(const protocol::Frame&) override { received_ns.store(drivers::steadyNowNs()); }
  void onStatus(const drivers::SourceStatus&) override {}
};

void BM_SerialPtyBytesInToFrameOut(benchmark::State& state) {
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
    state.SkipWithError("openpty failed");
    return;
  }
  termios t{};
  tcgetattr(slave, &t);
  cfmakeraw(&t);
  tcsetattr(slave, TCSANOW, &t);
  drivers::SerialOptions o;
  o.device = ttyname(slave);
  ::close(slave);
  drivers::SerialSource src(o);
  LatencySink sink;
  src.start(sink);
  while (src.status().reason != "port open, waiting for frames")
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::uint64_t seq = 0;
  double total_us = 0, worst_us = 0;
  for (auto _ : state) {
    protocol::link::EncodedFrame b = protocol::link::encodeFrame(frameFor(seq++));
    sink.received_ns.store(0);
    std::int64_t t0 = drivers::steadyNowNs();
    if (::write(master, b.data(), b.size()) != static_cast<ssize_t>(b.size())) break;
    std::int64_t got;
    while ((got = sink.received_ns.load()) == 0) {
    }
    double us = static_cast<double>(got - t0) / 1000.0;
    total_us += us;
    worst_us = std::max(worst_us, us);
  }
  src.stop();
  ::close(master);
  state.counters["mean_us"] = total_us / static_cast<double>(state.iterations());
  state.counters["max_us"] = worst_us;
}
BENCHMARK(BM_SerialPtyBytesInToFrameOut)->UseRealTime()->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
