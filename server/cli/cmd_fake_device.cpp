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
#include <cstring>
#include <iostream>
#include <optional>
#include <random>
#include <thread>

#include "drivers/clock.hpp"
#include "drivers/fake/fake_device_server.hpp"
#include "drivers/frame_source.hpp"
#include "drivers/source_uri.hpp"
#include "protocol/link/link_encoder.hpp"
#include "server/cli/cli_source.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/stop_signals.hpp"
#include "server/cli/fake_device_poses.hpp"
#include "server/daemon/layout_files.hpp"
#include "server/daemon/sim_generator.hpp"
#include "server/pipeline/frame_queue.hpp"

namespace emalive::cli {
namespace {

struct FakeDeviceArgs {
  std::string protocol = "serial";
  std::string listen = "127.0.0.1:0";
  std::string layout;
  double seconds = 0;
  drivers::FakeDeviceFaults net_faults;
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
  void onFrame(const protocol::Frame& f) override { queue.push(f); }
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

// ADDR:PORT or [V6]:PORT.
void splitListen(const std::string& listen, std::string& host, std::uint16_t& port) {
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size())
    throw UsageError("--listen '" + listen + "' is not ADDRESS:PORT (e.g. 127.0.0.1:30303)");
  host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string p = listen.substr(colon + 1);
  if (p.find_first_not_of("0123456789") != std::string::npos || p.size() > 5 || std::stoul(p) > 65535)
    throw UsageError("--listen '" + listen + "': port '" + p + "' is not a number from 0 to 65535");
  port = static_cast<std::uint16_t>(std::stoul(p));
}

// --protocol cs5|rtc3d: a network device server until SIGINT/SIGTERM, --seconds or the end of a
// finite source. Prints "listening on ADDR:PORT" on stdout once it accepts connections.
void runNetworkFakeDevice(const FakeDeviceArgs& a) {
  drivers::FakeDeviceOptions o;
  splitListen(a.listen, o.listen_address, o.port);
  o.faults = a.net_faults;
  o.faults.stall_ms = a.stall_ms;
  o.faults.stall_every_s = a.stall_every_s;
  o.faults.seed = a.seed;
  o.start_with_first_client = !a.no_wait;
  if (a.seconds < 0) throw UsageError("--seconds must be >= 0");
  std::optional<core::SensorLayout> layout;
  if (!a.layout.empty()) {
    try {
      layout = server::loadSensorLayout(a.layout);
    } catch (const server::UnknownLayoutError& e) {
      throw UsageError(e.what());
    }
    for (const auto& ch : layout->channels) o.labels.push_back(ch.name);
    if (a.protocol == "cs5") o.device_layout = cs5DeviceLayoutFor(*layout);
  }
  std::unique_ptr<server::BuiltinSession> builtin;
  std::unique_ptr<drivers::FrameSource> source = openCliSource(a.source, builtin);
  o.solve_poses = makeFakeDevicePoseSolver();
  std::unique_ptr<drivers::FakeDeviceServer> server;
  try {
    server = a.protocol == "cs5" ? drivers::makeCs5FakeDevice(std::move(source), o)
                                 : drivers::makeRtc3dFakeDevice(std::move(source), o);
  } catch (const std::runtime_error& e) {
    throw DataError(e.what());
  }
  StopSignals stop;
  server->start();
  std::cout << "listening on " << o.listen_address << ":" << server->port() << std::endl;
  const std::int64_t end_ns = a.seconds > 0 ? drivers::steadyNowNs() + static_cast<std::int64_t>(a.seconds * 1e9) : 0;
  while (!stop.requested() && !server->finished() && (end_ns == 0 || drivers::steadyNowNs() < end_ns))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  // After the last frame of a finite source, give connected clients a moment to take it.
  if (server->finished() && !stop.requested()) std::this_thread::sleep_for(std::chrono::milliseconds(a.linger_ms));
  server->stop();
  const drivers::FakeDeviceStats st = server->stats();
  std::cerr << "emalive fake-device (" << a.protocol << "): played " << st.frames_played << " frames, sent "
            << st.frames_sent << "; connections " << st.connections << ", dropped " << st.dropped_connections
            << "; stalls " << st.stalls << "; truncated " << st.truncated << ", oversized " << st.oversized
            << ", wrong sizes " << st.wrong_sized << "; missing items " << st.missing_items << "; counter jumps "
            << st.counter_jumps << " (" << st.frames_skipped_by_jumps << " skipped), repeats " << st.repeats << "\n";
}

void runFakeDevice(const FakeDeviceArgs& a) {
  if (a.protocol == "cs5" || a.protocol == "rtc3d") return runNetworkFakeDevice(a);
  if (a.protocol != "serial") throw UsageError("--protocol must be serial, cs5 or rtc3d");
  if (a.pty == !a.serial.empty()) throw UsageError("give exactly one of --serial PATH and --pty");
  if (a.corrupt < 0 || a.corrupt > 1) throw UsageError("--corrupt must be a probability in [0, 1]");
  if (a.drop < 0 || a.drop > 1) throw UsageError("--drop must be a probability in [0, 1]");
  if (a.stall_ms < 0) throw UsageError("--stall-ms must be >= 0");
  if (a.stall_every_s <= 0) throw UsageError("--stall-every must be > 0");

  std::unique_ptr<server::BuiltinSession> builtin;
  std::unique_ptr<drivers::FrameSource> source = openCliSource(a.source, builtin);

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

  StopSignals stop;

  if (a.pty && !a.no_wait) {
    while (!stop.requested() && !readerAttached(fd)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  server::FrameQueue queue(4096, server::OverflowPolicy::DropNewest);  // 20 s at 200 Hz
  QueueSink sink(queue);
  source->start(sink);
  std::mt19937_64 rng(a.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::uniform_int_distribution<int> byte(0, 255);
  const double rate = source->rateHz() > 0 ? source->rateHz() : protocol::kAg500RateHz;
  const std::uint64_t stall_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(a.stall_every_s * rate));
  std::uint64_t sent = 0, lost_bytes = 0, corrupted = 0, dropped = 0, stalls = 0;
  std::vector<std::uint8_t> out;
  protocol::Frame f;
  while (!stop.requested()) {
    if (!queue.pop(f, std::chrono::milliseconds(20))) {
      if (source->finished() || source->status().state == drivers::SourceState::Error) break;
      continue;
    }
    if (!f.isAg500Amplitudes())
      throw DataError("the device link carries AG500 amplitude frames (12 x 6) only; the source delivers " +
                      std::string(protocol::toString(f.kind)) + " of " + std::to_string(f.sensors) +
                      " sensors (use --protocol cs5 or rtc3d)");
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
    stop.takeRequested();
    std::int64_t until = drivers::steadyNowNs() + static_cast<std::int64_t>(a.linger_ms) * 1'000'000;
    while (!stop.requested() && drivers::steadyNowNs() < until && (!a.pty || readerAttached(fd)))
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::close(fd);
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
      "play a session at the real rate as a device: over the device link (serial port or new PTY), "
      "or as a Carstens cs5recorder or NDI Wave RTC3D server on TCP");
  sub->add_option("--protocol", args->protocol,
                  "serial (the device link; with --serial or --pty), cs5 (Carstens cs5recorder) or rtc3d (NDI Wave)")
      ->capture_default_str();
  sub->add_option("--listen", args->listen, "cs5/rtc3d: ADDRESS:PORT to listen on (port 0: any free port, printed)")
      ->capture_default_str();
  sub->add_option("--layout", args->layout,
                  "cs5/rtc3d: sensor layout (name in config/layouts or a file) for the device's sensor names; "
                  "cs5: ag500, ag501-12, ag501-16 or ag501-24 also pick the reply layout");
  sub->add_option("--seconds", args->seconds, "cs5/rtc3d: stop after N seconds (default: until SIGINT/SIGTERM)");
  sub->add_option("--drop-connection-every", args->net_faults.drop_connection_every_s,
                  "cs5/rtc3d: close the client's connection every N seconds of frames");
  sub->add_option("--truncate-every", args->net_faults.truncate_every_s,
                  "cs5/rtc3d: every N seconds send part of a packet, then close the connection");
  sub->add_option("--oversize-every", args->net_faults.oversize_every_s,
                  "cs5/rtc3d: every N seconds an oversized packet (rtc3d > 50000 bytes) or reply (cs5)");
  sub->add_option("--wrong-size-every", args->net_faults.wrong_size_every_s,
                  "cs5/rtc3d: every N seconds a packet or reply of a wrong size");
  sub->add_option("--missing-tool", args->net_faults.missing_tool_p,
                  "cs5/rtc3d: probability that a sensor's item is missing (rtc3d all 0xFF)");
  sub->add_option("--counter-jump-every", args->net_faults.counter_jump_every_s,
                  "cs5/rtc3d: every N seconds the counter skips --counter-jump values");
  sub->add_option("--counter-jump", args->net_faults.counter_jump, "values a counter jump skips")->capture_default_str();
  sub->add_option("--counter-repeat-every", args->net_faults.counter_repeat_every_s,
                  "cs5: every N seconds a poll is answered with the previous sample again");
  sub->add_option("--serial", args->serial, "write to this serial port or PTY (e.g. one end of socat)");
  sub->add_flag("--pty", args->pty,
                "create a pseudo-terminal, print its slave path on stdout, wait for a reader");
  sub->add_option("--source", args->source,
                  "frame source URI: replay:FILE.amp|FILE.pos[?speed=..&loop=1], replay:builtin (the built-in demo "
                  "session) or synth:[...]")
      ->capture_default_str();
  sub->add_option("--corrupt", args->corrupt, "probability that each byte sent is replaced by a random one");
  sub->add_option("--drop", args->drop, "probability that each byte is left out");
  sub->add_option("--stall-ms", args->stall_ms, "stop sending for N ms after every --stall-every seconds of frames");
  sub->add_option("--stall-every", args->stall_every_s, "seconds of frames between stalls")->capture_default_str();
  sub->add_option("--baud", args->baud, "line rate (ignored by PTYs)")->capture_default_str();
  sub->add_option("--seed", args->seed, "seed of the fault injection")->capture_default_str();
  sub->add_flag("--no-wait", args->no_wait,
                "start playing at once, even with no reader (--pty) or client (cs5: the first connection, "
                "rtc3d: the first StreamFrames; by default the session plays from its start for them)");
  sub->add_option("--linger-ms", args->linger_ms,
                  "after the last frame, wait up to N ms for the reader to close")->capture_default_str();
  sub->callback([args] { runFakeDevice(*args); });
}

}  // namespace emalive::cli
