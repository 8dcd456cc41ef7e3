// `emalive fake-device`: plays a session over the device link (docs/device-link.md) on a serial
// port or a new pseudo-terminal, at the source's real rate, with optional fault injection, so the
// whole serial path runs in CI and demos without hardware.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <random>
#include <thread>

#include "drivers/clock.hpp"
#include "drivers/frame_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/link/link_encoder.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/daemon/sim_generator.hpp"
#include "server/pipeline/frame_queue.hpp"

namespace emalive::cli {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void onStopSignal(int) { g_stop = 1; }

struct FakeDeviceArgs {
  std::string serial;
  bool pty = false;
  std::string source = "replay:builtin?loop=1";
  double corrupt = 0.0;
  double drop = 0.0;
  int stall_ms = 0;
  double stall_every_s = 1.0;
  unsigned baud = 921600;
  std::uint64_t seed = 1;
  bool no_wait = false;
  int linger_ms = 2000;
};

// Forwards frames into a queue the writer loop drains; status changes to stderr.
struct QueueSink : drivers::FrameSink {
  explicit QueueSink(server::FrameQueue& q) : queue(q) {}
  void onFrame(const protocol::AmpFrame& f) override { queue.push(f); }
  void onStatus(const drivers::SourceStatus& s) override {
    if (s.state == drivers::SourceState::Error)
      std::cerr << "emalive fake-device: source error: " << s.reason << "\n";
  }
  server::FrameQueue& queue;
};

speed_t baudConstant(unsigned baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    case 3000000: return B3000000;
    case 4000000: return B4000000;
    default: throw UsageError("--baud " + std::to_string(baud) + " is not a standard rate");
  }
}

void makeRaw(int fd, unsigned baud, const std::string& what) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) throw DataError(what + " is not a terminal: " + std::strerror(errno));
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  cfsetispeed(&t, baudConstant(baud));
  cfsetospeed(&t, baudConstant(baud));
  if (tcsetattr(fd, TCSANOW, &t) != 0) throw DataError("cannot configure " + what + ": " + std::strerror(errno));
}

bool readerAttached(int master_fd) {
  pollfd p{master_fd, POLLOUT, 0};
  if (poll(&p, 1, 0) < 0) return true;
  return (p.revents & POLLHUP) == 0;
}

// Writes with up to 200 ms of waiting for room; what cannot be written is lost, as on a wire
// with nobody listening. Returns bytes lost.
std::size_t writeOrLose(int fd, const std::uint8_t* p, std::size_t n) {
  std::size_t lost = 0;
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w > 0) {
      p += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd pf{fd, POLLOUT, 0};
      if (poll(&pf, 1, 200) > 0 && (pf.revents & POLLOUT) && !(pf.revents & POLLHUP)) continue;
    }
    lost += n;  // EIO (no reader on a PTY), full for too long, ...
    break;
  }
  return lost;
}

void runFakeDevice(const FakeDeviceArgs& a) {
  if (a.pty == !a.serial.empty()) throw UsageError("give exactly one of --serial PATH and --pty");
  if (a.corrupt < 0 || a.corrupt > 1) throw UsageError("--corrupt must be a probability in [0, 1]");
  if (a.drop < 0 || a.drop > 1) throw UsageError("--drop must be a probability in [0, 1]");
  if (a.stall_ms < 0) throw UsageError("--stall-ms must be >= 0");
  if (a.stall_every_s <= 0) throw UsageError("--stall-every must be > 0");

  std::unique_ptr<server::BuiltinSession> builtin;
  std::unique_ptr<drivers::FrameSource> source;
  try {
    source = server::openSimulatedOrDeviceSource(a.source, nullptr, builtin);
  } catch (const drivers::SourceUriError& e) {
    throw UsageError(e.what());
  }

  int fd = -1;
  if (a.pty) {
    fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0)
      throw DataError(std::string("cannot create a pseudo-terminal: ") + std::strerror(errno));
    makeRaw(fd, a.baud, "the new pseudo-terminal");
    const char* name = ptsname(fd);
    if (!name) throw DataError("ptsname failed");
    std::string slave = name;
    // Open and close the slave once: from then on the master reports POLLHUP until a reader
    // opens it, which is how we wait for one.
    int s = ::open(slave.c_str(), O_RDWR | O_NOCTTY);
    if (s >= 0) ::close(s);
    std::cout << slave << std::endl;
  } else {
    fd = ::open(a.serial.c_str(), O_RDWR | O_NOCTTY);
    if (fd < 0) throw DataError("cannot open " + a.serial + ": " + std::strerror(errno));
    makeRaw(fd, a.baud, a.serial);
  }
  int flags = fcntl(fd, F_GETFL);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);

  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  g_stop = 0;

  if (a.pty && !a.no_wait) {
    while (!g_stop && !readerAttached(fd)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  server::FrameQueue queue(1 << 16, server::OverflowPolicy::DropNewest);
  QueueSink sink(queue);
  source->start(sink);
  std::mt19937_64 rng(a.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  const double rate = source->rateHz() > 0 ? source->rateHz() : protocol::kAg500RateHz;
  const std::uint64_t stall_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(a.stall_every_s * rate));
  std::uint64_t sent = 0, lost_bytes = 0, corrupted = 0, dropped = 0, stalls = 0;
  std::vector<std::uint8_t> out;
  protocol::AmpFrame f;
  while (!g_stop) {
    if (!queue.pop(f, std::chrono::milliseconds(20))) {
      if (source->finished() || source->status().state == drivers::SourceState::Error) break;
      continue;
    }
    protocol::link::EncodedFrame bytes = protocol::link::encodeFrame(f);
    out.clear();
    for (std::uint8_t b : bytes) {
      if (a.drop > 0 && u01(rng) < a.drop) {
        ++dropped;
        continue;
      }
      if (a.corrupt > 0 && u01(rng) < a.corrupt) {
        b = static_cast<std::uint8_t>(byte(rng));
        ++corrupted;
      }
      out.push_back(b);
    }
    lost_bytes += writeOrLose(fd, out.data(), out.size());
    ++sent;
    if (a.stall_ms > 0 && sent % stall_every == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(a.stall_ms));
      ++stalls;
    }
  }
  source->stop();
  // Let the reader take the last bytes - closing a PTY master discards what its slave has not
  // read yet: wait until the reader closes (PTY) or the linger time passes. Also after SIGTERM,
  // so that every frame counted as sent reaches a reader that is still there; a second
  // signal ends the wait.
  {
    const int signals_seen = g_stop;
    g_stop = 0;
    std::int64_t until = drivers::steadyNowNs() + static_cast<std::int64_t>(a.linger_ms) * 1'000'000;
    while (!g_stop && drivers::steadyNowNs() < until && (!a.pty || readerAttached(fd)))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    g_stop = g_stop || signals_seen;
  }
  ::close(fd);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  std::cerr << "emalive fake-device: sent " << sent << " frames; bytes corrupted " << corrupted
            << ", dropped " << dropped << ", lost (no reader) " << lost_bytes << "; stalls " << stalls << "\n";
  drivers::SourceStatus st = source->status();
  if (st.state == drivers::SourceState::Error) throw DataError("source failed: " + st.reason);
}

}  // namespace

void addFakeDeviceCommand(CLI::App& app) {
  auto args = std::make_shared<FakeDeviceArgs>();
  CLI::App* sub = app.add_subcommand(
      "fake-device",
      "play a session over the device link on a serial port or a new PTY, at the real rate");
  sub->add_option("--serial", args->serial, "write to this serial port or PTY (e.g. one end of socat)");
  sub->add_flag("--pty", args->pty,
                "create a pseudo-terminal, print its slave path on stdout, wait for a reader");
  sub->add_option("--source", args->source, "frame source URI: replay:FILE.amp[?speed=..&loop=1], replay:builtin (the built-in demo session) or synth:[...]")
      ->capture_default_str();
  sub->add_option("--corrupt", args->corrupt, "probability that each byte sent is replaced by a random one");
  sub->add_option("--drop", args->drop, "probability that each byte is left out");
  sub->add_option("--stall-ms", args->stall_ms, "stop sending for N ms after every --stall-every seconds of frames");
  sub->add_option("--stall-every", args->stall_every_s, "seconds of frames between stalls")->capture_default_str();
  sub->add_option("--baud", args->baud, "line rate (ignored by PTYs)")->capture_default_str();
  sub->add_option("--seed", args->seed, "seed of the fault injection")->capture_default_str();
  sub->add_flag("--no-wait", args->no_wait, "with --pty: start at once, even with no reader");
  sub->add_option("--linger-ms", args->linger_ms,
                  "after the last frame, wait up to N ms for the reader to close")->capture_default_str();
  sub->callback([args] { runFakeDevice(*args); });
}

}  // namespace emalive::cli
