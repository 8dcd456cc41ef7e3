// server/hub over real loopback sockets, against a fake HubHandler: a WebSocket++ client (this
// file is the test's one WebSocket++ translation unit) and raw TCP for HTTP and for clients
// that misbehave. Assertions are on order, completeness and codes, never on timing; every wait
// is bounded.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "protocol/messages/coils_encoder.hpp"
#include "protocol/messages/mesh_encoder.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/hub/hub.hpp"
#include "server/hub/ws_logger.hpp"

using namespace emalive;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

class FakeHandler : public server::HubHandler {
 public:
  json session() override { return {{"type", "hello"}, {"protocol", 1}, {"rate", 200.0}}; }
  std::string meshTopology() override { return mesh_topology; }
  json status() override { return {{"type", "status"}}; }
  std::string metrics() override { return "emalive_fake_metric 1\n"; }
  server::HealthReply health() override { return {true, "ok", {{"status", "ok"}}}; }
  std::string bvhHeader(double) override { return "HIERARCHY\nMOTION\nFrames: 0\nFrame Time: 0.005\n"; }
  server::CommandOutcome command(const protocol::CommandRequest& c) override {
    commands.fetch_add(1);
    server::CommandOutcome o;
    o.result = {{"name", protocol::toString(c.name)}};
    return o;
  }
  std::atomic<int> commands{0};
  std::string mesh_topology;
};

std::shared_ptr<server::PublishedFrame> makeFrame(std::uint64_t seq) {
  protocol::CoilFrame f;
  f.times.seq = seq;
  f.times.t_device_s = double(seq) / 200.0;
  f.sensors.resize(12);
  for (auto& s : f.sensors) s = {{float(seq), 1.0f, 2.0f}, {0, 0, 1}, 1.0f, protocol::CoilStatus::Ok};
  auto p = std::make_shared<server::PublishedFrame>();
  p->times = f.times;
  p->coils_json = protocol::encodeCoilsJson(f, {});
  p->coils_binary = protocol::encodeCoilsBinary(f);
  p->bvh_line = "line " + std::to_string(seq);
  return p;
}

struct Message {
  bool text;
  std::string payload;
};

// The seq of a coils message (JSON or binary), if it is one.
std::optional<std::uint64_t> coilSeq(const Message& x) {
  if (x.text && !x.payload.empty() && x.payload[0] == '{') {
    auto j = json::parse(x.payload);
    if (j["type"] == "coils") return j["seq"].get<std::uint64_t>();
  } else if (!x.text) {
    if (auto f = protocol::decodeCoilsBinary(x.payload)) return f->times.seq;
  }
  return std::nullopt;
}

// A WebSocket++ client on its own thread, collecting every message.
class WsClient {
 public:
  using Client = websocketpp::client<websocketpp::config::asio_client>;
  using Msg = Message;

  explicit WsClient(const std::string& url, const std::string& origin = "") {
    c_.clear_access_channels(websocketpp::log::alevel::all);
    c_.clear_error_channels(websocketpp::log::elevel::all);
    c_.init_asio();
    c_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr m) {
      Msg msg{m->get_opcode() == websocketpp::frame::opcode::text, m->get_payload()};
      std::optional<std::uint64_t> seq = coilSeq(msg);
      std::lock_guard<std::mutex> l(mu_);
      if (seq) seqs_.push_back(*seq);
      msgs_.push_back(std::move(msg));
      cv_.notify_all();
    });
    c_.set_open_handler([this](websocketpp::connection_hdl) { set(opened_); });
    c_.set_fail_handler([this](websocketpp::connection_hdl h) {
      http_status_ = c_.get_con_from_hdl(h)->get_response().get_status_code();
      set(done_);
    });
    c_.set_close_handler([this](websocketpp::connection_hdl h) {
      close_code_ = c_.get_con_from_hdl(h)->get_remote_close_code();
      set(done_);
    });
    websocketpp::lib::error_code ec;
    con_ = c_.get_connection(url, ec);
    if (!origin.empty()) con_->append_header("Origin", origin);
    c_.connect(con_);
    thread_ = std::thread([this] { c_.run(); });
  }
  ~WsClient() {
    close();
    if (thread_.joinable()) thread_.join();
  }

  bool waitOpen() { return wait([&] { return opened_ || done_; }) && opened_; }
  bool waitDone() { return wait([&] { return done_.load(); }); }
  void send(const std::string& text) {
    c_.get_io_service().post([this, text] {
      websocketpp::lib::error_code ec;
      c_.send(con_->get_handle(), text, websocketpp::frame::opcode::text, ec);
    });
  }
  void sendBinary(const std::string& data) {
    c_.get_io_service().post([this, data] {
      websocketpp::lib::error_code ec;
      c_.send(con_->get_handle(), data, websocketpp::frame::opcode::binary, ec);
    });
  }
  void close() {
    c_.get_io_service().post([this] {
      websocketpp::lib::error_code ec;
      if (con_->get_state() == websocketpp::session::state::open) c_.close(con_->get_handle(), 1000, "bye", ec);
    });
  }
  // Waits until pred(messages) holds (bounded).
  template <typename P>
  bool waitMessages(P pred, std::chrono::seconds limit = 20s) {
    std::unique_lock<std::mutex> l(mu_);
    return cv_.wait_for(l, limit, [&] { return pred(msgs_); });
  }
  std::vector<Msg> messages() {
    std::lock_guard<std::mutex> l(mu_);
    return msgs_;
  }
  // Waits until at least n coil frames arrived (bounded).
  bool waitSeqs(std::size_t n) {
    std::unique_lock<std::mutex> l(mu_);
    return cv_.wait_for(l, 20s, [&] { return seqs_.size() >= n; });
  }
  std::vector<std::uint64_t> seqs() {
    std::lock_guard<std::mutex> l(mu_);
    return seqs_;
  }
  int closeCode() const { return close_code_; }
  int httpStatus() const { return http_status_; }

 private:
  void set(std::atomic<bool>& flag) {
    std::lock_guard<std::mutex> l(mu_);
    flag = true;
    cv_.notify_all();
  }
  template <typename P>
  bool wait(P pred) {
    std::unique_lock<std::mutex> l(mu_);
    return cv_.wait_for(l, 20s, pred);
  }
  Client c_;
  Client::connection_ptr con_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Msg> msgs_;
  std::vector<std::uint64_t> seqs_;
  std::atomic<bool> opened_{false}, done_{false};
  std::atomic<int> close_code_{0}, http_status_{0};
};

int countType(const std::vector<WsClient::Msg>& m, const std::string& type) {
  int n = 0;
  for (const auto& x : m)
    if (x.text && !x.payload.empty() && x.payload[0] == '{' && json::parse(x.payload).value("type", "") == type) ++n;
  return n;
}


// Raw HTTP/1.1 request over a loopback socket; returns the whole response.
std::string httpRequest(std::uint16_t port, const std::string& request) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "";
  }
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  ::send(fd, request.data(), request.size(), 0);
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    out.append(buf, std::size_t(n));
  }
  ::close(fd);
  return out;
}

std::string get(std::uint16_t port, const std::string& target, const std::string& method = "GET") {
  return httpRequest(port, method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
}

class HubTest : public ::testing::Test {
 protected:
  void startHub(server::HubOptions o = {}) {
    o.port = 0;
    if (o.static_root.empty()) o.static_root = root_;
    hub_ = std::make_unique<server::Hub>(o, handler_);
    hub_->start();
  }
  void SetUp() override {
    root_ = std::filesystem::temp_directory_path() / ("emalive-hub-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(root_ / "assets");
    std::ofstream(root_ / "index.html") << "<html>viewer</html>";
    std::ofstream(root_ / "assets/app.js") << "console.log(1)";
    std::ofstream(root_.parent_path() / "emalive-hub-secret.txt") << "secret";
  }
  void TearDown() override {
    if (hub_) hub_->shutdown();
    std::filesystem::remove_all(root_);
    std::filesystem::remove(root_.parent_path() / "emalive-hub-secret.txt");
  }
  std::string url(const std::string& query = "") const {
    return "ws://127.0.0.1:" + std::to_string(hub_->port()) + "/" + query;
  }
  // Publishes frames first..last, pausing whenever `gate` says the clients need time (no
  // timing assumptions: publishing is throttled on what the clients have received).
  void publishRange(std::uint64_t first, std::uint64_t last) {
    for (std::uint64_t s = first; s <= last; ++s) hub_->publish(makeFrame(s));
  }

  FakeHandler handler_;
  std::unique_ptr<server::Hub> hub_;
  std::filesystem::path root_;
};

}  // namespace

TEST_F(HubTest, SendsHelloFirstAndEveryFrameInOrderToASubscriber) {
  startHub();
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  ASSERT_TRUE(c.waitMessages([](auto& m) { return !m.empty(); }));
  EXPECT_EQ(json::parse(c.messages()[0].payload)["type"], "hello");
  c.send(R"({"type":"subscribe","streams":["coils","status"],"format":"json"})");
  ASSERT_TRUE(c.waitMessages([](auto& m) { return countType(m, "status") >= 1; }));
  // Publish in steps, each after the previous one arrived: a fast consumer gets every frame.
  for (std::uint64_t s = 0; s < 300; ++s) {
    hub_->publish(makeFrame(s));
    ASSERT_TRUE(c.waitSeqs(s + 1)) << s;
  }
  const auto seqs = c.seqs();
  ASSERT_EQ(seqs.size(), 300u);
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], i);
}

TEST_F(HubTest, BinaryCoilsCarryASendTimeAndBvhFollowsTheHeader) {
  startHub();
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  c.send(R"({"type":"subscribe","streams":["coils","bvh"]})");
  ASSERT_TRUE(c.waitMessages([](auto& m) {
    for (auto& x : m) if (x.text && x.payload.rfind("HIERARCHY", 0) == 0) return true;
    return false;
  }));
  hub_->publish(makeFrame(7));
  ASSERT_TRUE(c.waitMessages([](auto& m) { return m.size() >= 5; }));
  auto m = c.messages();
  auto f = protocol::decodeCoilsBinary(m[m.size() - 2].payload);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->times.seq, 7u);
  EXPECT_GT(f->times.t_sent_s, 1e9);  // wall clock, patched at send
  EXPECT_EQ(m.back().payload, "line 7");
}

TEST_F(HubTest, DecimatesToTheRequestedRate) {
  startHub();
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  c.send(R"({"type":"subscribe","streams":["coils"],"format":"json","rate":50})");
  ASSERT_TRUE(c.waitMessages([](auto& m) { return countType(m, "status") >= 1; }));
  for (std::uint64_t s = 0; s < 40; ++s) {
    hub_->publish(makeFrame(s));
    if (s % 4 == 0) {
      ASSERT_TRUE(c.waitSeqs(s / 4 + 1));
    }
  }
  const auto seqs = c.seqs();
  ASSERT_EQ(seqs.size(), 10u);
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], 4 * i);
}

TEST_F(HubTest, AClientThatNeverReadsIsClosedAndDoesNotStallOthers) {
  server::HubOptions o;
  o.limits.slow_client_close_s = 0.5;
  o.limits.client_buffer_bytes = 4096;
  startHub(o);
  // The stuck client: a raw socket that completes the handshake, subscribes, never reads.
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  int small = 4096;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(hub_->port());
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const std::string hs = "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
  ::send(fd, hs.data(), hs.size(), 0);
  // A masked client text frame: {"type":"subscribe","streams":["coils"],"format":"json"}
  const std::string sub = R"({"type":"subscribe","streams":["coils","bvh"],"format":"json"})";
  std::string frame = {char(0x81), char(0x80 | sub.size())};
  const char mask[4] = {1, 2, 3, 4};
  frame.append(mask, 4);
  for (std::size_t i = 0; i < sub.size(); ++i) frame += char(sub[i] ^ mask[i % 4]);
  ::send(fd, frame.data(), frame.size(), 0);

  WsClient good(url());
  ASSERT_TRUE(good.waitOpen());
  good.send(R"({"type":"subscribe","streams":["coils"],"format":"json"})");
  ASSERT_TRUE(good.waitMessages([](auto& m) { return m.size() >= 2; }));
  std::uint64_t s = 0;
  // Keep publishing (the good client paces us) until the hub gives up on the stuck one.
  const auto& counters = hub_->counters();
  while (counters.slow_closes.load() == 0 && s < 100000) {
    auto f = makeFrame(s);
    f->bvh_line.assign(32 * 1024, 'x');  // fills the stuck client's socket buffers quickly
    hub_->publish(f);
    ASSERT_TRUE(good.waitSeqs(s + 1)) << s;
    ++s;
  }
  EXPECT_EQ(counters.slow_closes.load(), 1u);
  EXPECT_GT(counters.frames_skipped.load(), 0u);
  const auto seqs = good.seqs();
  ASSERT_EQ(seqs.size(), s);  // the good client missed nothing
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], i);
  ::close(fd);
}

TEST_F(HubTest, GarbageOversizedAndBinaryMessagesGetErrorsOrCloseCodes) {
  server::HubOptions o;
  o.limits.max_message_bytes = 4096;
  startHub(o);
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  c.send("{not json");
  c.send(R"({"type":"launch"})");
  c.send(R"({"type":"subscribe","streams":"coils"})");
  c.send(R"({"type":"command","id":"c1","name":"seek","args":{}})");
  c.send(R"({"type":"command","id":"c2","name":"pause"})");
  c.send(R"({"type":"ping","t_client":5})");
  ASSERT_TRUE(c.waitMessages([](auto& m) { return m.size() >= 7; }));
  auto m = c.messages();
  EXPECT_EQ(json::parse(m[1].payload)["code"], "bad_json");
  EXPECT_EQ(json::parse(m[2].payload)["code"], "unknown_type");
  EXPECT_EQ(json::parse(m[3].payload)["code"], "bad_message");
  EXPECT_EQ(json::parse(m[4].payload)["ok"], false);
  EXPECT_EQ(json::parse(m[4].payload)["id"], "c1");
  EXPECT_EQ(json::parse(m[5].payload)["ok"], true);
  EXPECT_EQ(json::parse(m[6].payload)["type"], "pong");
  EXPECT_EQ(json::parse(m[6].payload)["t_client"], 5);
  c.send(std::string(8000, 'x'));
  ASSERT_TRUE(c.waitDone());
  EXPECT_EQ(c.closeCode(), 1009);

  WsClient b(url());
  ASSERT_TRUE(b.waitOpen());
  b.sendBinary("\x01\x02");
  ASSERT_TRUE(b.waitDone());
  EXPECT_EQ(b.closeCode(), 1003);
  EXPECT_EQ(handler_.commands.load(), 1);
}

TEST_F(HubTest, HundredClientsComingAndGoingLeaveASubscriberComplete) {
  startHub();
  WsClient steady(url());
  ASSERT_TRUE(steady.waitOpen());
  steady.send(R"({"type":"subscribe","streams":["coils"]})");
  ASSERT_TRUE(steady.waitMessages([](auto& m) { return m.size() >= 2; }));
  std::uint64_t s = 0;
  for (int round = 0; round < 4; ++round) {
    std::vector<std::unique_ptr<WsClient>> crowd;
    for (int i = 0; i < 25; ++i) {
      crowd.push_back(std::make_unique<WsClient>(url()));
      if (i % 2) crowd.back()->send(R"({"type":"subscribe","streams":["coils","bvh"],"format":"json"})");
      hub_->publish(makeFrame(s));
      ASSERT_TRUE(steady.waitSeqs(s + 1));
      ++s;
    }
    for (auto& c : crowd) EXPECT_TRUE(c->waitOpen());
    crowd.clear();  // close them all, some mid-stream
  }
  const auto seqs = steady.seqs();
  ASSERT_EQ(seqs.size(), s);
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], i);
  EXPECT_GE(hub_->counters().connections_total.load(), 101u);
}

TEST_F(HubTest, ViewerTokenAndOriginAreChecked) {
  server::HubOptions o;
  o.tokens.viewer_token = "0123456789abcdef-viewer";
  o.tokens.control_token = "0123456789abcdef-control";
  startHub(o);
  WsClient none(url());
  ASSERT_TRUE(none.waitDone());
  EXPECT_EQ(none.httpStatus(), 401);
  WsClient wrong(url("?token=0123456789abcdef-viewex"));
  ASSERT_TRUE(wrong.waitDone());
  EXPECT_EQ(wrong.httpStatus(), 401);
  WsClient evil(url("?token=0123456789abcdef-viewer"), "http://evil.example");
  ASSERT_TRUE(evil.waitDone());
  EXPECT_EQ(evil.httpStatus(), 403);
  WsClient ok(url("?token=0123456789abcdef-viewer"), "http://127.0.0.1:" + std::to_string(hub_->port()));
  ASSERT_TRUE(ok.waitOpen());
  ok.send(R"({"type":"command","id":"a","name":"pause"})");
  ok.send(R"({"type":"command","id":"b","name":"pause","token":"0123456789abcdef-control"})");
  ASSERT_TRUE(ok.waitMessages([](auto& m) { return m.size() >= 3; }));
  auto m = ok.messages();
  EXPECT_EQ(json::parse(m[1].payload)["code"], "unauthorized");
  EXPECT_EQ(json::parse(m[2].payload)["ok"], true);
  EXPECT_EQ(handler_.commands.load(), 1);
  EXPECT_NE(get(hub_->port(), "/api/session").find("401"), std::string::npos);
  EXPECT_NE(get(hub_->port(), "/api/session?token=0123456789abcdef-viewer").find("200 OK"), std::string::npos);
}

TEST_F(HubTest, ServesHttpResourcesAndRefusesTraversal) {
  startHub();
  const auto port = hub_->port();
  std::string r = get(port, "/");
  EXPECT_NE(r.find("200 OK"), std::string::npos);
  EXPECT_NE(r.find("<html>viewer</html>"), std::string::npos);
  r = get(port, "/assets/app.js");
  EXPECT_NE(r.find("text/javascript"), std::string::npos);
  r = get(port, "/assets/app.js", "HEAD");
  EXPECT_NE(r.find("Content-Length: 14"), std::string::npos);
  EXPECT_EQ(r.find("console.log"), std::string::npos);
  EXPECT_NE(get(port, "/healthz").find("200 OK"), std::string::npos);
  r = get(port, "/metrics");
  EXPECT_NE(r.find("emalive_fake_metric 1"), std::string::npos);
  EXPECT_NE(r.find("# TYPE emalive_clients gauge"), std::string::npos);
  EXPECT_NE(get(port, "/api/session").find("\"hello\""), std::string::npos);
  EXPECT_NE(get(port, "/api/mesh").find("404"), std::string::npos);
  for (const char* bad : {"/../emalive-hub-secret.txt", "/%2e%2e/emalive-hub-secret.txt", "/assets/../../emalive-hub-secret.txt",
                          "/assets/", "/nothing-here", "/%zz"}) {
    r = get(port, bad);
    EXPECT_EQ(r.find("secret"), std::string::npos) << bad;
    EXPECT_NE(r.find("404"), std::string::npos) << bad << "\n" << r.substr(0, 200);
  }
  EXPECT_NE(get(port, "/", "POST").find("405"), std::string::npos);
  EXPECT_NE(get(port, "/", "DELETE").find("405"), std::string::npos);
}

TEST_F(HubTest, ShutdownClosesClientsWithGoingAway) {
  startHub();
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  hub_->shutdown();
  ASSERT_TRUE(c.waitDone());
  EXPECT_EQ(c.closeCode(), 1001);
}

TEST_F(HubTest, MeshSubscribersGetAKeyframeThenDeltasThatDecode) {
  handler_.mesh_topology = R"({"tongue":{"vertices":[],"triangles":[]}})";
  startHub();
  WsClient c(url());
  ASSERT_TRUE(c.waitOpen());
  c.send(R"({"type":"subscribe","streams":["mesh"],"mesh_encoding":"int16"})");
  ASSERT_TRUE(c.waitMessages([](auto& m) { return countType(m, "status") >= 1; }));
  std::vector<std::vector<float>> sent;
  for (std::uint64_t s = 0; s < 12; ++s) {
    auto f = makeFrame(s);
    auto mesh = std::make_shared<protocol::MeshFrame>();
    for (int i = 0; i < 300; ++i) mesh->tongue_xyz.push_back(float(i % 7) + 0.01f * float(s * (i % 5)));
    sent.push_back(mesh->tongue_xyz);
    f->mesh = mesh;
    hub_->publish(f);
    ASSERT_TRUE(c.waitMessages([&](auto& m) {
      std::size_t n = 0;
      for (auto& x : m) n += !x.text;
      return n >= s + 1;
    }));
  }
  protocol::MeshDecoder dec;
  std::size_t k = 0;
  for (const auto& x : c.messages()) {
    if (x.text) continue;
    auto d = dec.decode(x.payload);
    ASSERT_TRUE(d) << k;
    EXPECT_EQ(d->times.seq, k);
    EXPECT_EQ(bool(d->flags & protocol::kMeshFlagKeyframe), k == 0) << k;
    for (std::size_t i = 0; i < sent[k].size(); ++i) {
      const float step = (d->bounds[3 + i % 3] - d->bounds[i % 3]) / 65534.0f;
      ASSERT_NEAR(d->tongue_xyz[i], sent[k][i], 0.51f * step + 1e-5f);
    }
    ++k;
  }
  EXPECT_EQ(k, 12u);
}

// WebSocket++'s "fatal" is fatal to one connection (a client reset mid-write): debug in our
// logger, so the default level shows none of the probe's 290 lines for 300 resets (issue 14).
TEST(WsLogger, ConnectionErrorsAreDebugAndTheAccessLogIsTrace) {
  namespace wl = websocketpp::log;
  server::WsLogger<wl::elevel> elog(wl::elevel::all, wl::channel_type_hint::error);
  server::WsLogger<wl::alevel> alog(wl::alevel::all, wl::channel_type_hint::access);
  elog.set_channels(wl::elevel::all);
  alog.set_channels(wl::alevel::all);
  logging::setLevel(logging::Level::Info);
  EXPECT_FALSE(elog.dynamic_test(wl::elevel::fatal));
  EXPECT_FALSE(elog.dynamic_test(wl::elevel::rerror));
  testing::internal::CaptureStderr();
  elog.write(wl::elevel::fatal, "handle_write_frame error: asio.system:32 (Broken pipe)");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  logging::setLevel(logging::Level::Debug);
  EXPECT_TRUE(elog.dynamic_test(wl::elevel::fatal));
  EXPECT_FALSE(alog.dynamic_test(wl::alevel::connect)) << "access lines only at trace";
  testing::internal::CaptureStderr();
  elog.write(wl::elevel::fatal, "handle_write_frame error: asio.system:32 (Broken pipe)");
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("[debug] websocket: [fatal] handle_write_frame error"), std::string::npos) << out;
  elog.clear_channels(wl::elevel::all);
  EXPECT_FALSE(elog.dynamic_test(wl::elevel::fatal));
  logging::setLevel(logging::Level::Info);
}
