#pragma once
// WebSocket++'s two loggers (error and access) routed into ours (server/log/log.hpp). Included
// by hub.cpp only, the one translation unit with WebSocket++.
//
// Levels: WebSocket++ says "fatal" for what is fatal to one connection, e.g. a client that
// resets mid-write ("handle_write_frame error"), and "rerror"/"warn" for other per-connection
// trouble. None of it concerns the server as a whole (that surfaces as exceptions the hub
// handles), so all of it is debug; its info/library/devel chatter and the access log are trace.
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/logger/levels.hpp>

#include "server/log/log.hpp"

namespace emalive::server {

template <typename Names>
class WsLogger {
 public:
  using level = websocketpp::log::level;

  explicit WsLogger(websocketpp::log::channel_type_hint::value hint = websocketpp::log::channel_type_hint::access)
      : error_log_(hint == websocketpp::log::channel_type_hint::error) {}
  WsLogger(level static_channels, websocketpp::log::channel_type_hint::value hint)
      : static_channels_(static_channels), error_log_(hint == websocketpp::log::channel_type_hint::error) {}

  void set_channels(level channels) { dynamic_channels_ |= (channels & static_channels_); }
  void clear_channels(level channels) { dynamic_channels_ &= ~channels; }

  void write(level channel, std::string const& msg) { write(channel, msg.c_str()); }
  void write(level channel, char const* msg) {
    if (!dynamic_test(channel)) return;
    logging::logf(ourLevel(channel), "websocket: [%s] %s", Names::channel_name(channel), msg);
  }

  bool static_test(level channel) const { return (channel & static_channels_) != 0; }
  // Also asks our logger, so WebSocket++ does not even format what would not be printed.
  bool dynamic_test(level channel) const {
    return (channel & dynamic_channels_) != 0 && logging::enabled(ourLevel(channel));
  }

 private:
  logging::Level ourLevel(level channel) const {
    namespace e = websocketpp::log;
    if (!error_log_) return logging::Level::Trace;
    if (channel & (e::elevel::fatal | e::elevel::rerror | e::elevel::warn)) return logging::Level::Debug;
    return logging::Level::Trace;
  }

  level static_channels_ = 0xffffffff;
  level dynamic_channels_ = 0;
  bool error_log_;
};

// websocketpp::config::asio with the two loggers replaced.
struct WsConfig : public websocketpp::config::asio {
  using type = WsConfig;
  using base = websocketpp::config::asio;
  using elog_type = WsLogger<websocketpp::log::elevel>;
  using alog_type = WsLogger<websocketpp::log::alevel>;

  struct transport_config : public base::transport_config {
    using concurrency_type = type::concurrency_type;
    using alog_type = type::alog_type;
    using elog_type = type::elog_type;
    using request_type = type::request_type;
    using response_type = type::response_type;
    using socket_type = websocketpp::transport::asio::basic_socket::endpoint;
  };
  using transport_type = websocketpp::transport::asio::endpoint<transport_config>;
};

}  // namespace emalive::server
