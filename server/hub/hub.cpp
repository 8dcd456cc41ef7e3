// The only translation unit of the server that includes WebSocket++ (C++17, standalone Asio).
// Everything touching a connection runs on the network thread: handlers, timers and the posted
// fan-out. Other threads only post (publish, statusChanged, shutdown).
#include "server/hub/hub.hpp"

#include "drivers/thread_priority.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include "protocol/messages/binary_header.hpp"
#include "protocol/messages/server_messages.hpp"
#include "server/hub/auth_backoff.hpp"
#include "server/hub/http_util.hpp"
#include "server/hub/prometheus_text.hpp"
#include "server/hub/ws_logger.hpp"
#include "server/log/log.hpp"

namespace emalive::server {
namespace {

using WsServer = websocketpp::server<WsConfig>;
using ConnPtr = WsServer::connection_ptr;
using Hdl = websocketpp::connection_hdl;
using MessagePtr = WsServer::message_ptr;
using Op = websocketpp::frame::opcode::value;
using SteadyTime = std::chrono::steady_clock::time_point;

constexpr std::size_t kPublishQueue = 64;  // frames waiting for the network thread
constexpr int kUnauthorizedLimit = 5;      // unauthorised commands before close 1008
constexpr auto kTick = std::chrono::milliseconds(10);

// WebSocket close codes of docs/protocol.md.
constexpr websocketpp::close::status::value kCloseGoingAway = 1001;
constexpr websocketpp::close::status::value kCloseUnsupported = 1003;
constexpr websocketpp::close::status::value kClosePolicy = 1008;
constexpr websocketpp::close::status::value kCloseSlowConsumer = 4000;
constexpr websocketpp::close::status::value kCloseRateLimit = 4001;
constexpr websocketpp::close::status::value kCloseKeepAlive = 4002;

double wallNowS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
std::int64_t steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double secondsSince(SteadyTime t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

const char kNoClientPage[] =
    "<!doctype html><meta charset=utf-8><title>emalive</title>"
    "<p>emalive is running, but the web client is not built (web-client/dist is missing).</p>"
    "<p>Session: <a href=\"/api/session\">/api/session</a> &middot; "
    "<a href=\"/metrics\">/metrics</a> &middot; <a href=\"/healthz\">/healthz</a></p>";

struct Client {
  ConnPtr con;
  bool subscribed = false;
  protocol::SubscribeRequest sub;
  std::uint64_t decimation = 1;      // keep every k-th frame
  std::uint64_t decimation_count = 0;
  std::shared_ptr<const PublishedFrame> slot;  // newest frame not yet sent
  std::optional<protocol::MeshEncoder> mesh_encoder;
  bool mesh_keyframe = true;          // next mesh message must be a keyframe
  std::uint64_t sent = 0, skipped = 0;
  std::optional<SteadyTime> overloaded_since;
  SteadyTime last_heard = std::chrono::steady_clock::now();
  double tokens = 0;                  // message token bucket
  SteadyTime tokens_at = std::chrono::steady_clock::now();
  int rate_strikes = 0;
  int unauthorized = 0;
  bool closing = false;
  std::string address;                // the peer's IP address (token backoff)
};

}  // namespace

struct Hub::Impl {
  Impl(HubOptions o, HubHandler& h) : options(std::move(o)), handler(h) {}

  HubOptions options;
  HubHandler& handler;
  std::atomic<double> source_rate_hz{options.source_rate_hz};
  asio::io_context io;
  WsServer ws;
  std::thread thread;
  std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work;
  std::unique_ptr<asio::steady_timer> tick_timer, ping_timer, status_timer, shutdown_timer, retry_timer;
  bool retry_armed = false;  // network thread
  std::map<Hdl, Client, std::owner_less<Hdl>> clients;
  std::vector<std::string> origins;
  AuthBackoff auth_backoff;  // network thread
  std::uint16_t bound_port = 0;
  bool started = false;
  std::atomic<bool> stopping{false};
  std::mutex shutdown_mutex;
  bool shut_down = false;

  std::mutex publish_mutex;  // guards the two below
  std::deque<std::shared_ptr<const PublishedFrame>> pending;
  bool drain_posted = false;

  HubCounters counters;
  LatencyStats send_latency, total_latency;
  std::shared_ptr<const std::string> latest_palate;  // network thread only
  std::shared_ptr<const std::string> latest_target_set;  // network thread only

  // ---- setup -------------------------------------------------------------------------------
  void start() {
    ws.init_asio(&io);
    // Every channel on: our logger's level decides (ws_logger.hpp; --log-level debug shows client resets).
    ws.set_access_channels(websocketpp::log::alevel::all);
    ws.set_error_channels(websocketpp::log::elevel::all);
    ws.set_reuse_addr(true);
    ws.set_max_message_size(options.limits.max_message_bytes);
    ws.set_max_http_body_size(options.limits.max_message_bytes);
    ws.set_close_handshake_timeout(2000);
    ws.set_open_handshake_timeout(5000);
    ws.set_listen_backlog(128);
    ws.set_tcp_post_init_handler([this](Hdl h) { onTcpPostInit(h); });
    ws.set_validate_handler([this](Hdl h) { return guard(false, [&] { return onValidate(h); }); });
    ws.set_http_handler([this](Hdl h) { guard(0, [&] { onHttp(h); return 0; }); });
    ws.set_open_handler([this](Hdl h) { guard(0, [&] { onOpen(h); return 0; }); });
    ws.set_close_handler([this](Hdl h) { onGone(h); });
    ws.set_fail_handler([this](Hdl h) { onGone(h); });
    ws.set_message_handler([this](Hdl h, MessagePtr m) { guard(0, [&] { onMessage(h, m); return 0; }); });
    ws.set_pong_handler([this](Hdl h, std::string) {
      if (auto it = clients.find(h); it != clients.end()) it->second.last_heard = std::chrono::steady_clock::now();
      return true;
    });

    asio::error_code aec;
    const auto address = asio::ip::make_address(options.bind_address, aec);
    if (aec)
      throw std::runtime_error("cannot listen on '" + options.bind_address + "': not an IP address");
    websocketpp::lib::error_code ec;
    ws.listen(asio::ip::tcp::endpoint(address, options.port), ec);
    if (ec)
      throw std::runtime_error("cannot listen on " + options.bind_address + ":" +
                               std::to_string(options.port) + ": " + ec.message());
    bound_port = ws.get_local_endpoint(aec).port();
    ws.start_accept(ec);
    if (ec) throw std::runtime_error("cannot accept connections: " + ec.message());

    origins = options.allowed_origins;
    if (origins.empty()) {
      const std::string p = ":" + std::to_string(bound_port);
      origins = {"http://127.0.0.1" + p, "http://localhost" + p, "http://[::1]" + p};
      if (options.bind_address != "127.0.0.1" && options.bind_address != "0.0.0.0" &&
          options.bind_address != "::")
        origins.push_back("http://" + options.bind_address + p);
    }

    work.emplace(asio::make_work_guard(io));
    tick_timer = std::make_unique<asio::steady_timer>(io);
    retry_timer = std::make_unique<asio::steady_timer>(io);
    ping_timer = std::make_unique<asio::steady_timer>(io);
    status_timer = std::make_unique<asio::steady_timer>(io);
    shutdown_timer = std::make_unique<asio::steady_timer>(io);
    armTick();
    armPing();
    armStatus();
    started = true;
    thread = std::thread([this] { runLoop(); });
  }

  void runLoop() {
    if (const std::string why = drivers::setCurrentThreadRealtime(options.realtime_priority); !why.empty())
      logging::logf(logging::Level::Warn, "hub: network thread keeps normal scheduling (%s)", why.c_str());
    for (;;) {
      try {
        io.run();
        return;
      } catch (const std::exception& e) {
        static logging::RateLimited limit;
        limit.logf(logging::Level::Error, "hub: network thread error: %s", e.what());
      }
    }
  }

  // Runs a handler body; an exception there must not take down the network thread.
  template <typename T, typename F>
  T guard(T fallback, F&& body) {
    try {
      return body();
    } catch (const std::exception& e) {
      static logging::RateLimited limit;
      limit.logf(logging::Level::Error, "hub: handler error: %s", e.what());
      return fallback;
    }
  }

  // ---- timers ------------------------------------------------------------------------------
  // A frame held in a client's slot while its send queue drains is retried after 1 ms rather
  // than at the next 10 ms tick: a viewer of the mesh at 400 Hz is above the buffer limit for a
  // moment after every burst of frames, and the tick alone would add up to 10 ms to them.
  // WebSocket++ has no drain callback to wait on instead.
  void armRetry() {
    if (retry_armed || stopping) return;
    retry_armed = true;
    retry_timer->expires_after(std::chrono::milliseconds(1));
    retry_timer->async_wait([this](const asio::error_code& ec) {
      retry_armed = false;
      if (ec || stopping) return;
      for (auto& [hdl, c] : clients)
        if (c.slot) service(c);
    });
  }

  void armTick() {
    tick_timer->expires_after(kTick);
    tick_timer->async_wait([this](const asio::error_code& ec) {
      if (ec || stopping) return;
      for (auto& [hdl, c] : clients) service(c);
      armTick();
    });
  }

  void armPing() {
    tick(*ping_timer, options.limits.ping_interval_s, [this] {
      for (auto& [hdl, c] : clients) {
        if (c.closing) continue;
        if (secondsSince(c.last_heard) > options.limits.pong_timeout_s) {
          close(c, kCloseKeepAlive, "keep-alive timeout");
          continue;
        }
        websocketpp::lib::error_code ec;
        c.con->ping("", ec);
      }
      armPing();
    });
  }

  void armStatus() {
    tick(*status_timer, 1.0, [this] {
      broadcastStatus();
      armStatus();
    });
  }

  template <typename F>
  void tick(asio::steady_timer& timer, double seconds, F f) {
    timer.expires_after(std::chrono::microseconds(static_cast<std::int64_t>(seconds * 1e6)));
    timer.async_wait([this, f](const asio::error_code& ec) {
      if (ec || stopping) return;
      guard(0, [&] { f(); return 0; });
    });
  }

  // ---- handshake and HTTP ------------------------------------------------------------------
  void onTcpPostInit(Hdl h) {
    websocketpp::lib::error_code ec;
    ConnPtr con = ws.get_con_from_hdl(h, ec);
    if (ec) return;
    asio::error_code aec;
    con->get_raw_socket().set_option(asio::ip::tcp::no_delay(true), aec);
  }

  enum class Auth { Ok, Missing, Wrong, Backoff };

  static std::string peerAddress(const ConnPtr& con) {
    asio::error_code ec;
    const auto ep = con->get_raw_socket().remote_endpoint(ec);
    return ec ? std::string("?") : ep.address().to_string();
  }

  // Checks a presented token against `secret` under the per-address backoff (auth_backoff.hpp).
  // No token presented is not a guess and is not counted.
  Auth checkToken(const std::optional<std::string>& presented, const std::string& secret, const std::string& address,
                  double& wait_s) {
    if (!presented || presented->empty()) return Auth::Missing;
    const auto now = std::chrono::steady_clock::now();
    if ((wait_s = auth_backoff.waitS(address, now)) > 0) {
      auth_backoff.countRefusal();
      return Auth::Backoff;
    }
    if (constantTimeEquals(*presented, secret)) {
      auth_backoff.succeeded(address);
      return Auth::Ok;
    }
    auth_backoff.failed(address, now);
    return Auth::Wrong;
  }

  Auth viewerAuth(const ConnPtr& con, double& wait_s) {
    if (options.tokens.viewer_token.empty()) return Auth::Ok;
    std::optional<std::string> presented = queryParam(con->get_resource(), "token");
    const std::string auth = con->get_request_header("Authorization");
    const std::string prefix = "Bearer ";
    if (!presented && auth.compare(0, prefix.size(), prefix) == 0) presented = auth.substr(prefix.size());
    return checkToken(presented, options.tokens.viewer_token, peerAddress(con), wait_s);
  }

  static std::string backoffText(double wait_s) {
    return "too many failed tokens from this address: retry in " + std::to_string(int(std::ceil(wait_s))) + " s";
  }

  // Without a viewer token the data is open to whoever reaches the port, so a request must name
  // the server by an IP literal, localhost or an allowed origin's host (docs/security.md).
  bool hostOk(const ConnPtr& con) const {
    return !options.tokens.viewer_token.empty() || hostAllowed(con->get_request_header("Host"), origins);
  }
  // One Host header of the form host[:port], with or without a viewer token. WebSocket++ joins
  // repeated headers with ", ", which the strict parse refuses.
  static bool hostWellFormed(const ConnPtr& con) { return parseHostHeader(con->get_request_header("Host")).has_value(); }
  static constexpr const char* kMalformedHost = "malformed Host header (one host[:port] expected)";

  bool onValidate(Hdl h) {
    ConnPtr con = ws.get_con_from_hdl(h);
    const auto refuse = [&](websocketpp::http::status_code::value code, const std::string& why) {
      counters.rejected_total.fetch_add(1);
      con->set_status(code);
      con->set_body(why + "\n");
      con->replace_header("Content-Type", "text/plain; charset=utf-8");
      con->replace_header("X-Content-Type-Options", "nosniff");
      return false;
    };
    if (stopping) return refuse(websocketpp::http::status_code::service_unavailable, "shutting down");
    if (!hostWellFormed(con)) return refuse(websocketpp::http::status_code::bad_request, kMalformedHost);
    if (!hostOk(con)) return refuse(websocketpp::http::status_code::forbidden, "this Host is not allowed (DNS rebinding guard)");
    double wait_s = 0;
    switch (viewerAuth(con, wait_s)) {
      case Auth::Ok: break;
      case Auth::Backoff:
        con->replace_header("Retry-After", std::to_string(int(std::ceil(wait_s))));
        return refuse(websocketpp::http::status_code::too_many_requests, backoffText(wait_s));
      case Auth::Missing:
      case Auth::Wrong: return refuse(websocketpp::http::status_code::unauthorized, "a valid viewer token is required (?token=)");
    }
    const std::string origin = con->get_request_header("Origin");
    if (!origin.empty() && std::find(origins.begin(), origins.end(), origin) == origins.end())
      return refuse(websocketpp::http::status_code::forbidden, "origin '" + origin + "' is not allowed");
    if (clients.size() >= options.limits.max_clients)
      return refuse(websocketpp::http::status_code::service_unavailable, "too many clients");
    return true;
  }

  void onHttp(Hdl h) {
    counters.http_requests.fetch_add(1);
    ConnPtr con = ws.get_con_from_hdl(h);
    const std::string method = con->get_request().get_method();
    const std::string target = con->get_resource();
    const std::string path(targetPath(target));
    const bool head = method == "HEAD";
    const auto reply = [&](websocketpp::http::status_code::value code, const std::string& type,
                           std::string body) {
      con->set_status(code);
      con->replace_header("Content-Type", type);
      con->replace_header("Cache-Control", "no-cache");
      con->replace_header("X-Content-Type-Options", "nosniff");
      con->replace_header("Referrer-Policy", "no-referrer");  // tokens travel in URLs (?token=)
      const std::size_t size = body.size();
      if (head) {
        con->set_body("");
        con->replace_header("Content-Length", std::to_string(size));
      } else {
        con->set_body(std::move(body));
      }
    };
    using S = websocketpp::http::status_code::value;
    if (method != "GET" && !head) {
      con->replace_header("Allow", "GET, HEAD");
      return reply(S::method_not_allowed, "text/plain", "only GET and HEAD are accepted\n");
    }
    if (!hostWellFormed(con)) return reply(S::bad_request, "text/plain", std::string(kMalformedHost) + "\n");
    if (!hostOk(con)) return reply(S::forbidden, "text/plain", "this Host is not allowed (DNS rebinding guard)\n");
    // /healthz itself is public (a monitor needs no token); its details are not.
    const bool verbose_health = path == "/api/health" || (path == "/healthz" && queryParam(target, "verbose").has_value());
    const bool private_path = path.rfind("/api/", 0) == 0 || path == "/metrics" || verbose_health;
    if (private_path) {
      double wait_s = 0;
      switch (viewerAuth(con, wait_s)) {
        case Auth::Ok: break;
        case Auth::Backoff:
          con->replace_header("Retry-After", std::to_string(int(std::ceil(wait_s))));
          return reply(S::too_many_requests, "text/plain", backoffText(wait_s) + "\n");
        case Auth::Missing:
        case Auth::Wrong: return reply(S::unauthorized, "text/plain", "a valid viewer token is required (?token=)\n");
      }
    }
    if (path == "/healthz" || path == "/api/health") {
      const HealthReply h = handler.health();
      const S code = h.serving ? S::ok : S::service_unavailable;
      if (verbose_health) return reply(code, "application/json", h.detail.dump());
      return reply(code, "text/plain", h.summary + "\n");
    }
    if (path == "/metrics") {
      std::string text = handler.metrics();
      appendMetrics(text);
      return reply(S::ok, "text/plain; version=0.0.4; charset=utf-8", std::move(text));
    }
    if (path == "/api/session") return reply(S::ok, "application/json", handler.session().dump());
    // The status message of the stream (docs/protocol.md) for scripts and monitoring, without "client".
    if (path == "/api/status") return reply(S::ok, "application/json", handler.status().dump());
    if (path == "/api/mesh") {
      std::string mesh = handler.meshTopology();
      if (mesh.empty()) return reply(S::not_found, "application/json", "{\"error\":\"no rig is loaded\"}");
      return reply(S::ok, "application/json", std::move(mesh));
    }
    if (path.rfind("/api/", 0) == 0) return reply(S::not_found, "application/json", "{\"error\":\"no such resource\"}");
    if (auto file = resolveStaticFile(options.static_root, target)) {
      std::ifstream in(*file, std::ios::binary);
      std::ostringstream body;
      body << in.rdbuf();
      if (in.bad()) return reply(S::internal_server_error, "text/plain", "cannot read file\n");
      return reply(S::ok, contentTypeFor(*file), body.str());
    }
    if (path == "/" || path == "/index.html") return reply(S::ok, "text/html; charset=utf-8", kNoClientPage);
    reply(S::not_found, "text/plain", "not found\n");
  }

  // ---- connections -------------------------------------------------------------------------
  void onOpen(Hdl h) {
    Client c;
    c.con = ws.get_con_from_hdl(h);
    c.address = peerAddress(c.con);
    c.tokens = options.limits.message_burst;
    auto& client = clients.emplace(h, std::move(c)).first->second;
    counters.clients.store(clients.size());
    counters.connections_total.fetch_add(1);
    // A handshake that completed after shutdown began (its open handler was still queued when
    // the closes went out) is closed the same way.
    if (stopping) return close(client, kCloseGoingAway, "server shutting down");
    sendText(client, handler.session().dump());
  }

  void onGone(Hdl h) {
    clients.erase(h);
    counters.clients.store(clients.size());
  }

  void close(Client& c, websocketpp::close::status::value code, const std::string& reason) {
    if (c.closing) return;
    c.closing = true;
    c.slot.reset();
    websocketpp::lib::error_code ec;
    c.con->close(code, reason, ec);
  }

  void sendText(Client& c, const std::string& text) { send(c, text.data(), text.size(), Op::text); }

  void send(Client& c, const void* data, std::size_t size, Op op) {
    if (c.closing) return;
    const websocketpp::lib::error_code ec = c.con->send(data, size, op);
    if (!ec) {
      counters.messages_sent.fetch_add(1, std::memory_order_relaxed);
      counters.bytes_sent.fetch_add(size, std::memory_order_relaxed);
    }
  }

  void sendError(Client& c, protocol::ErrorCode code, const std::string& message) {
    counters.protocol_errors.fetch_add(1);
    sendText(c, protocol::makeError(code, message));
  }

  bool takeToken(Client& c) {
    const auto now = std::chrono::steady_clock::now();
    c.tokens = std::min(options.limits.message_burst,
                        c.tokens + options.limits.messages_per_s *
                                       std::chrono::duration<double>(now - c.tokens_at).count());
    c.tokens_at = now;
    if (c.tokens >= 1.0) {
      c.tokens -= 1.0;
      if (c.tokens >= options.limits.message_burst - 1.0) c.rate_strikes = 0;
      return true;
    }
    return false;
  }

  void onMessage(Hdl h, MessagePtr msg) {
    auto it = clients.find(h);
    if (it == clients.end()) return;
    Client& c = it->second;
    if (c.closing) return;
    c.last_heard = std::chrono::steady_clock::now();
    if (msg->get_opcode() != Op::text) {
      counters.protocol_errors.fetch_add(1);
      return close(c, kCloseUnsupported, "binary messages are not accepted");
    }
    if (!takeToken(c)) {
      if (++c.rate_strikes > static_cast<int>(options.limits.message_burst)) {
        counters.protocol_errors.fetch_add(1);
        return close(c, kCloseRateLimit, "message rate limit exceeded repeatedly");
      }
      return sendError(c, protocol::ErrorCode::RateLimited, "too many messages: at most " +
                       std::to_string(int(options.limits.messages_per_s)) + " a second");
    }
    protocol::ParseResult parsed = protocol::parseClientMessage(msg->get_payload());
    if (!parsed.message) {
      if (!parsed.error.id.empty()) {
        counters.protocol_errors.fetch_add(1);
        return sendText(c, protocol::makeNack(parsed.error.id, parsed.error.code, parsed.error.message));
      }
      return sendError(c, parsed.error.code, parsed.error.message);
    }
    if (auto* s = std::get_if<protocol::SubscribeRequest>(&*parsed.message)) return subscribe(c, *s);
    if (auto* p = std::get_if<protocol::PingRequest>(&*parsed.message))
      return sendText(c, protocol::makePong(p->t_client, wallNowS()));
    command(c, std::get<protocol::CommandRequest>(*parsed.message));
  }

  void subscribe(Client& c, const protocol::SubscribeRequest& s) {
    c.sub = s;
    c.subscribed = true;
    c.decimation = 1;
    if (s.rate_hz && source_rate_hz.load() > 0)
      c.decimation = std::max<std::uint64_t>(1, std::llround(source_rate_hz.load() / *s.rate_hz));
    c.decimation_count = 0;
    c.slot.reset();
    c.mesh_keyframe = true;
    c.mesh_encoder.reset();
    if (s.mesh) c.mesh_encoder.emplace(s.mesh_encoding, options.mesh_keyframe_interval);
    sendStatus(c, handler.status());
    if (s.mesh && handler.meshTopology().empty())
      sendError(c, protocol::ErrorCode::Unavailable, "subscribe: no rig is loaded, there is no mesh stream");
    if (s.bvh) {
      const std::string header = handler.bvhHeader(source_rate_hz.load() / double(c.decimation));
      if (header.empty()) sendError(c, protocol::ErrorCode::Unavailable, "subscribe: the bvh stream is not available");
      else sendText(c, header);
    }
    if (s.palate && latest_palate) sendText(c, *latest_palate);
    if (s.targets && latest_target_set) sendText(c, *latest_target_set);
  }

  void command(Client& c, const protocol::CommandRequest& cmd) {
    // A viewer token alone lets its holders watch, not command: without a control token there is
    // no one the server may take commands from (docs/security.md).
    if (options.tokens.commandsDisabled()) {
      counters.protocol_errors.fetch_add(1);
      sendText(c, protocol::makeNack(cmd.id, protocol::ErrorCode::Unauthorized, kCommandsDisabledText));
      if (++c.unauthorized >= kUnauthorizedLimit) close(c, kClosePolicy, "repeated unauthorised commands");
      return;
    }
    double wait_s = 0;
    const Auth auth = options.tokens.control_token.empty() ? Auth::Ok
                      : checkToken(cmd.token, options.tokens.control_token, c.address, wait_s);
    if (auth == Auth::Backoff) {
      counters.protocol_errors.fetch_add(1);
      sendText(c, protocol::makeNack(cmd.id, protocol::ErrorCode::RateLimited, backoffText(wait_s)));
      return;
    }
    if (auth != Auth::Ok) {
      counters.protocol_errors.fetch_add(1);
      sendText(c, protocol::makeNack(cmd.id, protocol::ErrorCode::Unauthorized, "a valid control token is required"));
      if (++c.unauthorized >= kUnauthorizedLimit) close(c, kClosePolicy, "repeated unauthorised commands");
      return;
    }
    CommandOutcome out = handler.command(cmd);
    if (out.ok) sendText(c, protocol::makeAck(cmd.id, out.result));
    else sendText(c, protocol::makeNack(cmd.id, out.code, out.error));
    // Commands that change what the status says: everyone subscribed to it hears at once.
    using protocol::CommandName;
    if (cmd.name == CommandName::RecordStart || cmd.name == CommandName::RecordStop || cmd.name == CommandName::SetTargets ||
        cmd.name == CommandName::TargetsStart || cmd.name == CommandName::TargetsPause ||
        cmd.name == CommandName::TargetsResume || cmd.name == CommandName::TargetsStop ||
        cmd.name == CommandName::TemplateStart || cmd.name == CommandName::TemplateStop)
      broadcastStatus();
  }

  double clientRate(const Client& c) const { return source_rate_hz.load() / double(c.decimation); }

  void sendStatus(Client& c, const nlohmann::json& status) {
    protocol::ClientStatusInfo info{c.sent, c.skipped, c.subscribed ? clientRate(c) : 0.0};
    nlohmann::json j = protocol::withClient(status, info);
    j["t_sent"] = wallNowS();
    sendText(c, j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }

  void broadcastStatus() {
    bool any = false;
    for (auto& [h, c] : clients) any |= c.subscribed && c.sub.status && !c.closing;
    if (!any) return;
    const nlohmann::json status = handler.status();
    for (auto& [h, c] : clients)
      if (c.subscribed && c.sub.status && !c.closing) sendStatus(c, status);
  }

  // ---- fan-out -----------------------------------------------------------------------------
  void enqueue(std::shared_ptr<const PublishedFrame> frame) {
    counters.frames_published.fetch_add(1, std::memory_order_relaxed);
    bool post = false;
    {
      std::lock_guard<std::mutex> lock(publish_mutex);
      if (pending.size() >= kPublishQueue) {
        pending.pop_front();
        counters.hub_drops.fetch_add(1);
      }
      pending.push_back(std::move(frame));
      if (!drain_posted) drain_posted = post = true;
    }
    if (post) asio::post(io, [this] { guard(0, [&] { drain(); return 0; }); });
  }

  void drain() {
    std::deque<std::shared_ptr<const PublishedFrame>> frames;
    {
      std::lock_guard<std::mutex> lock(publish_mutex);
      frames.swap(pending);
      drain_posted = false;
    }
    if (stopping) return;
    for (auto& f : frames) fanOut(f);
  }

  void announceTargetSet(std::shared_ptr<const std::string> message) {
    latest_target_set = std::move(message);
    for (auto& [h, c] : clients)
      if (c.subscribed && c.sub.targets && !c.closing) sendText(c, *latest_target_set);
  }

  bool wantsFrames(const Client& c) const {
    return c.subscribed && !c.closing &&
           (c.sub.coils || c.sub.bvh || c.sub.targets || c.sub.template_stream || (c.sub.mesh && c.mesh_encoder));
  }

  void fanOut(const std::shared_ptr<const PublishedFrame>& frame) {
    if (frame->palate_message) {
      // Not through the latest-frame slot: one small text message a second that a client
      // which skips frames must still get.
      latest_palate = frame->palate_message;
      for (auto& [h, c] : clients)
        if (c.subscribed && c.sub.palate && !c.closing) sendText(c, *latest_palate);
    }
    if (frame->target_set_message) announceTargetSet(frame->target_set_message);
    // Events bypass the slot and the decimation: a client that skips frames still gets each one.
    if (!frame->target_events.empty())
      for (auto& [h, c] : clients)
        if (c.subscribed && c.sub.targets && !c.closing)
          for (const std::string& e : frame->target_events) sendText(c, e);
    for (auto& [h, c] : clients) {
      if (!wantsFrames(c)) continue;
      if (c.decimation_count++ % c.decimation != 0) continue;
      if (c.slot) {
        ++c.skipped;
        counters.frames_skipped.fetch_add(1, std::memory_order_relaxed);
        c.mesh_keyframe = true;
      }
      c.slot = frame;
      service(c);
    }
  }

  // Sends the slot if the client's queue allows; tracks sustained overload.
  void service(Client& c) {
    if (c.closing) return;
    if (c.con->get_buffered_amount() > options.limits.client_buffer_bytes) {
      if (!c.overloaded_since) c.overloaded_since = std::chrono::steady_clock::now();
      else if (secondsSince(*c.overloaded_since) > options.limits.slow_client_close_s) {
        counters.slow_closes.fetch_add(1);
        return close(c, kCloseSlowConsumer, "slow consumer: frames queued for too long");
      }
      if (c.slot) armRetry();
      return;
    }
    c.overloaded_since.reset();
    if (!c.slot) return;
    std::shared_ptr<const PublishedFrame> f = std::move(c.slot);
    c.slot.reset();
    sendFrame(c, *f);
  }

  void sendFrame(Client& c, const PublishedFrame& f) {
    const double t_sent = wallNowS();
    if (c.sub.coils) {
      if (c.sub.format == protocol::StreamFormat::Json) {
        protocol::CoilsJson j = f.coils_json;
        protocol::patchCoilsJsonTimeSent(j, t_sent);
        send(c, j.text.data(), j.text.size(), Op::text);
      } else {
        std::string b = f.coils_binary;
        protocol::patchBinaryTimeSent(b, t_sent);
        send(c, b.data(), b.size(), Op::binary);
      }
    }
    if (c.sub.bvh && !f.bvh_line.empty()) send(c, f.bvh_line.data(), f.bvh_line.size(), Op::text);
    if (c.sub.targets && !f.targets_message.empty()) send(c, f.targets_message.data(), f.targets_message.size(), Op::text);
    if (c.sub.template_stream && !f.template_message.empty()) {
      send(c, f.template_message.data(), f.template_message.size(), Op::text);
      if (!f.template_mesh.empty()) {
        std::string m = f.template_mesh;
        protocol::patchBinaryTimeSent(m, t_sent);
        send(c, m.data(), m.size(), Op::binary);
      }
    }
    if (c.sub.mesh && c.mesh_encoder && f.mesh) {
      protocol::FrameTimes times = f.times;
      times.t_sent_s = t_sent;
      const std::string m = c.mesh_encoder->encode(times, *f.mesh, c.mesh_keyframe);
      c.mesh_keyframe = false;
      send(c, m.data(), m.size(), Op::binary);
    }
    ++c.sent;
    const std::int64_t now = steadyNowNs();
    if (f.t_published_ns) send_latency.record(double(now - f.t_published_ns) * 1e-9);
    if (f.t_received_ns) total_latency.record(double(now - f.t_received_ns) * 1e-9);
  }

  // ---- shutdown ----------------------------------------------------------------------------
  void beginShutdown() {
    stopping = true;
    websocketpp::lib::error_code ec;
    ws.stop_listening(ec);
    tick_timer->cancel();
    retry_timer->cancel();
    ping_timer->cancel();
    status_timer->cancel();
    for (auto& [h, c] : clients) close(c, kCloseGoingAway, "server shutting down");
    const SteadyTime now = std::chrono::steady_clock::now();
    waitForCloses(now + std::chrono::milliseconds(100), now + std::chrono::milliseconds(2500));
  }

  // Polls until every client has gone (but not before `settle`, so that handshakes whose open
  // handler was already queued are opened and closed too) or the deadline passes.
  void waitForCloses(SteadyTime settle, SteadyTime deadline) {
    const SteadyTime now = std::chrono::steady_clock::now();
    if ((clients.empty() && now > settle) || now > deadline) {
      for (auto& [h, c] : clients) {
        websocketpp::lib::error_code ec;
        c.con->terminate(ec);
      }
      work.reset();
      io.stop();
      return;
    }
    shutdown_timer->expires_after(std::chrono::milliseconds(20));
    shutdown_timer->async_wait([this, settle, deadline](const asio::error_code&) { waitForCloses(settle, deadline); });
  }

  void appendMetrics(std::string& out) const {
    PrometheusText text(out);
    const auto counter = [&](const char* name, const char* help, const char* type, std::uint64_t v) {
      text.metric(name, help, type, v);
    };
    counter("emalive_clients", "Open WebSocket connections.", "gauge", counters.clients.load());
    counter("emalive_connections_total", "WebSocket connections accepted.", "counter", counters.connections_total.load());
    counter("emalive_connections_rejected_total", "WebSocket handshakes refused (token, origin, limit).", "counter", counters.rejected_total.load());
    counter("emalive_ws_messages_sent_total", "WebSocket messages handed to sockets.", "counter", counters.messages_sent.load());
    counter("emalive_ws_bytes_sent_total", "WebSocket payload bytes handed to sockets.", "counter", counters.bytes_sent.load());
    counter("emalive_hub_frames_total", "Frames published to the hub.", "counter", counters.frames_published.load());
    counter("emalive_client_frames_skipped_total", "Frames a slow client skipped (latest-frame slot overwritten).", "counter", counters.frames_skipped.load());
    counter("emalive_hub_drops_total", "Frames dropped before fan-out (network thread behind).", "counter", counters.hub_drops.load());
    counter("emalive_slow_client_closes_total", "Clients closed with 4000 (sustained overload).", "counter", counters.slow_closes.load());
    counter("emalive_protocol_errors_total", "Client messages answered with an error or a policy close.", "counter", counters.protocol_errors.load());
    counter("emalive_http_requests_total", "HTTP requests served.", "counter", counters.http_requests.load());
    counter("emalive_auth_failures_total", "Wrong viewer or control tokens presented.", "counter", auth_backoff.failuresTotal());
    counter("emalive_auth_backoff_refusals_total", "Token attempts refused unchecked while their address backs off.", "counter", auth_backoff.refusalsTotal());
    counter("emalive_auth_backoff_addresses", "Addresses with failed tokens remembered.", "gauge", auth_backoff.addresses());
  }
};

Hub::Hub(HubOptions options, HubHandler& handler)
    : impl_(std::make_unique<Impl>(std::move(options), handler)) {}

Hub::~Hub() { shutdown(); }

void Hub::start() { impl_->start(); }
std::uint16_t Hub::port() const { return impl_->bound_port; }

void Hub::publish(std::shared_ptr<const PublishedFrame> frame) {
  if (!impl_->started || impl_->stopping) return;
  impl_->enqueue(std::move(frame));
}

void Hub::setSourceRate(double rate_hz) {
  if (rate_hz > 0) impl_->source_rate_hz = rate_hz;
}

void Hub::setTargetSet(std::shared_ptr<const std::string> message) {
  if (!impl_->started) {  // before the network thread runs: nobody to tell yet
    impl_->latest_target_set = std::move(message);
    return;
  }
  if (impl_->stopping) return;
  asio::post(impl_->io, [impl = impl_.get(), message = std::move(message)] {
    impl->guard(0, [&] { impl->announceTargetSet(message); return 0; });
  });
}

void Hub::statusChanged() {
  if (!impl_->started || impl_->stopping) return;
  asio::post(impl_->io, [impl = impl_.get()] { impl->guard(0, [&] { impl->broadcastStatus(); return 0; }); });
}

void Hub::shutdown() {
  std::lock_guard<std::mutex> lock(impl_->shutdown_mutex);
  if (impl_->shut_down || !impl_->started) return;
  impl_->shut_down = true;
  asio::post(impl_->io, [impl = impl_.get()] { impl->beginShutdown(); });
  if (impl_->thread.joinable()) impl_->thread.join();
}

const HubCounters& Hub::counters() const { return impl_->counters; }
const LatencyStats& Hub::sendLatency() const { return impl_->send_latency; }
const LatencyStats& Hub::totalLatency() const { return impl_->total_latency; }
void Hub::appendMetrics(std::string& out) const { impl_->appendMetrics(out); }

}  // namespace emalive::server
