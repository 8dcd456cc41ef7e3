#include "drivers/cs5/cs5_fake_device.hpp"

#include <asio/post.hpp>
#include <asio/steady_timer.hpp>
#include <asio/write.hpp>
#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <stdexcept>

#include "protocol/device/cs5_text.hpp"

namespace emalive::drivers {

using protocol::Cs5Layout;
using protocol::Cs5Snapshot;
using Fault = Cs5SampleStore::Fault;

namespace {

constexpr std::size_t kOversizeExtraBytes = 16;
constexpr std::size_t kMaxBufferedInput = 64 * 1024;

std::optional<Cs5Layout> layoutOption(const std::string& name) {
  if (name.empty()) return std::nullopt;
  if (auto l = protocol::cs5LayoutByName(name)) return l;
  throw std::runtime_error("cs5 fake device: unknown device layout '" + name +
                           "' (expected ag500, ag501-12, ag501-16 or ag501-24)");
}

std::string normalised(const std::string& line) {
  std::size_t b = 0, e = line.size();
  while (b < e && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(line[e - 1]))) --e;
  std::string s = line.substr(b, e - b);
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

struct Cs5FakeDevice::Connection {
  Connection(asio::ip::tcp::socket s, asio::io_context& io) : socket(std::move(s)), timer(io) {}
  asio::ip::tcp::socket socket;
  asio::steady_timer timer;  // a stalled answer
  protocol::Cs5LineSplitter lines;
  std::array<std::uint8_t, 4096> buf{};
  std::vector<std::string> out;  // queued writes, front first
  bool writing = false;
  bool close_after_write = false;
  bool open = true;
  bool paused = false;         // a `data` answer is waiting (stall, first sample): later lines wait
  bool waiting_first = false;  // ... for the first sample
  bool stalled_once = false;   // the waiting answer has had its stall
  std::shared_ptr<const Cs5Snapshot> last_sent;
  std::uint64_t last_index = 0;  // store index of last_sent
};

Cs5FakeDevice::Cs5FakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options)
    : options_(std::move(options)), source_(std::move(source)), acceptor_(io_) {
  if (!source_) throw std::runtime_error("cs5 fake device: no source to play");
  store_ = std::make_unique<Cs5SampleStore>(layoutOption(options_.device_layout), options_.solve_poses,
                                            options_.faults, source_->rateHz());
  const std::string where = options_.listen_address + ":" + std::to_string(options_.port);
  asio::error_code ec;
  asio::ip::tcp::resolver resolver(io_);
  auto results = resolver.resolve(options_.listen_address, std::to_string(options_.port),
                                  asio::ip::tcp::resolver::passive | asio::ip::tcp::resolver::numeric_service, ec);
  if (ec || results.empty())
    throw std::runtime_error("cs5 fake device: cannot listen on " + where + ": " +
                             (ec ? ec.message() : std::string("no such address")));
  const asio::ip::tcp::endpoint ep = results.begin()->endpoint();
  acceptor_.open(ep.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(ep, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cs5 fake device: cannot listen on " + where + ": " + ec.message());
  port_ = acceptor_.local_endpoint(ec).port();
}

Cs5FakeDevice::~Cs5FakeDevice() { stop(); }

void Cs5FakeDevice::start() {
  if (started_ || stopped_) return;
  started_ = true;
  store_->setOnFirstSample([this] { asio::post(io_, [this] { onFirstSample(); }); });
  if (!options_.start_with_first_client) startSource();
  startAccept();
  thread_ = std::thread([this] { io_.run(); });
}

void Cs5FakeDevice::startSource() {
  if (source_started_.exchange(true)) return;
  source_->start(*store_);
}

void Cs5FakeDevice::stop() {
  if (stopped_) return;
  stopped_ = true;
  source_->stop();  // no frame (and no post) after this
  if (thread_.joinable()) {
    asio::post(io_, [this] { shutdownAll(); });
    thread_.join();
  } else {
    shutdownAll();
  }
}

void Cs5FakeDevice::shutdownAll() {
  stopping_ = true;
  asio::error_code ignored;
  acceptor_.close(ignored);
  const std::vector<ConnectionPtr> all = connections_;
  for (const auto& c : all) close(c);
}

FakeDeviceStats Cs5FakeDevice::stats() const {
  FakeDeviceStats s;
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    s = stats_;
  }
  const Cs5SampleStore::PlayStats p = store_->playStats();
  s.frames_played = p.frames_played;
  s.missing_items = p.missing_items;
  s.counter_jumps = p.counter_jumps;
  s.frames_skipped_by_jumps = p.frames_skipped_by_jumps;
  return s;
}

void Cs5FakeDevice::startAccept() {
  acceptor_.async_accept([this](const asio::error_code& ec, asio::ip::tcp::socket socket) {
    if (stopping_ || !acceptor_.is_open()) return;
    if (!ec) {
      asio::error_code ignored;
      socket.set_option(asio::ip::tcp::no_delay(true), ignored);
      auto c = std::make_shared<Connection>(std::move(socket), io_);
      connections_.push_back(c);
      count([](FakeDeviceStats& s) { ++s.connections; });
      startSource();  // with start_with_first_client: the session plays from its start for this client
      write(c, "200 Welcome\n");
      startRead(c);
    }
    startAccept();
  });
}

void Cs5FakeDevice::startRead(const ConnectionPtr& c) {
  c->socket.async_read_some(asio::buffer(c->buf), [this, c](const asio::error_code& ec, std::size_t n) {
    if (ec || !c->open || stopping_) return close(c);
    c->lines.feed(c->buf.data(), n);
    if (c->lines.pending().size() > kMaxBufferedInput) return close(c);
    processLines(c);
    if (c->open) startRead(c);
  });
}

void Cs5FakeDevice::processLines(const ConnectionPtr& c) {
  while (c->open && !c->paused && !c->close_after_write) {
    std::optional<std::string> line = c->lines.next();
    if (!line) {
      if (c->lines.overlong()) write(c, "500 line too long\n", true);
      return;
    }
    runCommand(c, *line);
  }
}

void Cs5FakeDevice::startRecording() {
  recording_ = true;
  prepared_ = false;
  ++sweep_number_;
}

void Cs5FakeDevice::runCommand(const ConnectionPtr& c, const std::string& line) {
  const std::string cmd = normalised(line);
  if (cmd.empty()) return;
  count([](FakeDeviceStats& s) { ++s.commands; });
  if (cmd == "data") return answerData(c);
  if (cmd == "simplestart") {
    if (recording_) recording_ = false;
    else startRecording();
    return write(c, "200 Ok\n");
  }
  if (cmd == "click") {
    prepared_ = true;
    return write(c, "200 Ok\n");
  }
  if (cmd == "go") {
    if (!recording_) startRecording();
    return write(c, "200 Ok\n");
  }
  if (cmd == "sprepare") {
    if (recording_) return write(c, "409 rsRecording: a sweep is being recorded\n.\n");
    prepared_ = true;
    return write(c, "200-rsPreparing\n200 rsPrepared\n.\n");
  }
  if (cmd == "sstart") {
    if (recording_) return write(c, "409 rsRecording: already recording\n.\n");
    startRecording();
    return write(c, "200 Ok\nsweep " + std::to_string(sweep_number_) + "\n.\n");
  }
  if (cmd == "sstop") {
    if (!recording_) return write(c, "409 rsOff: not recording\n.\n");
    recording_ = false;
    return write(c, "200 Ok\nsweep " + std::to_string(sweep_number_) + "\n.\n");
  }
  if (cmd == "exit") return write(c, "200 Bye\n", true);
  write(c, "500 unknown command '" + protocol::cs5Printable(line, 40) + "'\n");
}

void Cs5FakeDevice::answerData(const ConnectionPtr& c) {
  if (!c->stalled_once && store_->takeFault(Fault::Stall)) {
    count([](FakeDeviceStats& s) { ++s.stalls; });
    c->paused = true;
    c->stalled_once = true;
    c->timer.expires_after(std::chrono::milliseconds(options_.faults.stall_ms));
    c->timer.async_wait([this, c](const asio::error_code& ec) {
      if (ec || !c->open || stopping_) return;
      c->paused = false;
      answerData(c);
      processLines(c);
    });
    return;
  }
  c->stalled_once = false;
  const std::optional<Cs5Layout> layout = store_->layout();
  std::uint64_t index = 0;
  std::shared_ptr<const Cs5Snapshot> sample = store_->nextFor(c->last_index, &index);
  if (!layout) {  // the layout comes with the first frame: answer then
    c->paused = true;
    c->waiting_first = true;
    return;
  }
  if (store_->takeFault(Fault::DropConnection)) {
    count([](FakeDeviceStats& s) { ++s.dropped_connections; });
    return close(c);
  }
  Cs5Snapshot s;
  s.layout = *layout;
  bool repeated = false;
  if (sample) {
    if (c->last_sent && store_->takeFault(Fault::CounterRepeat)) {
      sample = c->last_sent;
      index = c->last_index;
      repeated = true;
    }
    s = *sample;
    s.sweep_recording = recording_;
    s.sweep_number = sweep_number_;
  }
  std::vector<std::uint8_t> reply = protocol::encodeCs5Snapshot(s);  // all zeros before the first sample
  std::string bytes(reply.begin(), reply.end());
  if (store_->takeFault(Fault::Truncate)) {
    count([](FakeDeviceStats& st) { ++st.truncated; });
    return write(c, bytes.substr(0, bytes.size() / 2), true);
  }
  if (store_->takeFault(Fault::Oversize)) {
    count([](FakeDeviceStats& st) { ++st.oversized; });
    return write(c, bytes + std::string(kOversizeExtraBytes, '\xEE'));
  }
  if (store_->takeFault(Fault::WrongSize)) {
    count([](FakeDeviceStats& st) { ++st.wrong_sized; });
    return write(c, bytes.substr(0, bytes.size() * 3 / 4));
  }
  if (sample) {
    // Counted before the write starts: asio may send at once, and a client that has the reply
    // must find it in the stats.
    c->last_sent = sample;
    c->last_index = index;
    const bool fresh = !served_any_ || sample->counter > max_served_counter_;
    if (fresh) {
      served_any_ = true;
      max_served_counter_ = sample->counter;
    }
    count([&](FakeDeviceStats& st) {
      if (fresh) ++st.frames_sent;
      if (repeated) ++st.repeats;
    });
  }
  write(c, std::move(bytes));
}

void Cs5FakeDevice::onFirstSample() {
  if (stopping_) return;
  const std::vector<ConnectionPtr> all = connections_;
  for (const auto& c : all) {
    if (!c->open || !c->waiting_first) continue;
    c->waiting_first = false;
    c->paused = false;
    answerData(c);
    processLines(c);
  }
}

void Cs5FakeDevice::write(const ConnectionPtr& c, std::string bytes, bool close_after) {
  if (!c->open) return;
  c->out.push_back(std::move(bytes));
  if (close_after) c->close_after_write = true;
  if (!c->writing) startWrite(c);
}

void Cs5FakeDevice::startWrite(const ConnectionPtr& c) {
  c->writing = true;
  asio::async_write(c->socket, asio::buffer(c->out.front()), [this, c](const asio::error_code& ec, std::size_t) {
    c->writing = false;
    if (ec || !c->open) return close(c);
    c->out.erase(c->out.begin());
    if (!c->out.empty()) return startWrite(c);
    if (c->close_after_write) close(c);
  });
}

void Cs5FakeDevice::close(const ConnectionPtr& c) {
  if (!c->open) return;
  c->open = false;
  asio::error_code ignored;
  c->socket.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  c->socket.close(ignored);
  c->timer.cancel();
  connections_.erase(std::remove(connections_.begin(), connections_.end(), c), connections_.end());
}

std::unique_ptr<FakeDeviceServer> makeCs5FakeDevice(std::unique_ptr<FrameSource> source, FakeDeviceOptions options) {
  return std::make_unique<Cs5FakeDevice>(std::move(source), std::move(options));
}

}  // namespace emalive::drivers
