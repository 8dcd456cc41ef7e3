// `emalive serve`: the live daemon (server/daemon), HTTP + WebSocket on one port (server/hub).
// Without arguments: the simulated device replaying the built-in demo session (replay:builtin,
// server/daemon/builtin_session.hpp) in a loop, viewer on http://127.0.0.1:8080/.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <pthread.h>
#include <unistd.h>

#include <cerrno>

#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/daemon/daemon.hpp"

namespace emalive::cli {
namespace {

struct ServeArgs {
  std::string config, source, layout, rig, bind, record, targets;
  bool rig_given = false;
  int port = -1;
  std::string web_root;
};

server::DaemonConfig buildConfig(const ServeArgs& a) {
  server::DaemonConfig c = a.config.empty() ? server::DaemonConfig{} : server::loadDaemonConfig(a.config);
  if (!a.source.empty()) c.source = a.source;
  if (!a.layout.empty()) c.layout = a.layout;
  if (a.rig_given) c.rig = a.rig == "none" ? "" : a.rig;
  if (!a.targets.empty()) c.targets = a.targets;
  if (!a.bind.empty()) c.http.bind = a.bind;
  if (a.port >= 0) c.http.port = static_cast<std::uint16_t>(a.port);
  if (!a.web_root.empty()) c.http.web_root = a.web_root;
  if (!a.record.empty()) {
    c.recording.dir = a.record;
    c.recording.start = true;
  }
  c.validate(a.config.empty() ? "command line" : a.config + " + command line");
  if (!server::isLoopbackAddress(c.http.bind) && c.security.viewer_token.empty())
    throw UsageError("binding " + c.http.bind + " (not loopback) needs an access token: set security.viewer_token "
                     "(and security.control_token for commands) in the --config file, or bind 127.0.0.1");
  return c;
}

void runServe(const ServeArgs& args) {
  const server::DaemonConfig config = buildConfig(args);
  // SIGINT/SIGTERM are blocked here, before any thread exists, so every thread of the daemon
  // inherits the block and the main thread takes them with sigwait (no handler: nothing
  // async-signal-unsafe, and no restarted system call can swallow the signal).
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  server::Daemon daemon(config);
  daemon.start();
  std::string host = config.http.bind;
  if (host.find(':') != std::string::npos) host = "[" + host + "]";
  std::printf("emalive serve: source %s, layout %s, %s coordinates\nemalive serve: listening on http://%s:%u/\n",
              config.source.c_str(), config.layout.c_str(), server::toString(config.pipeline.coordinates), host.c_str(),
              unsigned(daemon.port()));
  if (daemon.config().recording.start) std::printf("emalive serve: recording into %s\n", config.recording.dir.c_str());
  if (config.security.commandsDisabled())
    std::printf("emalive serve: commands (pause, seek, speed, record_start, ...) are disabled: "
                "security.viewer_token is set without security.control_token\n");
  std::fflush(stdout);

  int sig = 0;
  while (sigwait(&stop, &sig) != 0) {
  }
  std::printf("emalive serve: %s received, shutting down\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  std::fflush(stdout);
  daemon.stop();
  std::printf("emalive serve: stopped after %llu frames\n", static_cast<unsigned long long>(daemon.framesProcessed()));
  std::fflush(stdout);
}

}  // namespace

void addServeCommand(CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  CLI::App* sub = app.add_subcommand(
      "serve",
      "run the live daemon: source -> solver -> head frame -> WebSocket/HTTP streaming (docs/protocol.md). "
      "Without arguments: a simulated session, viewer on http://127.0.0.1:8080/");
  sub->add_option("--config", args->config, "JSON configuration (config/default.json documents every key)");
  sub->add_option("--source", args->source,
                  "source URI: cs5:HOST[:PORT] (Carstens AG500/AG501), rtc3d:HOST[:PORT] (NDI Wave), replay:FILE.amp|.pos, "
                  "replay:builtin (default, the demo session), serial:/dev/ttyUSB0, usb:VID:PID, synth:");
  sub->add_option("--layout", args->layout,
                  "sensor layout: a name in config/layouts (mngu0, ag501-12, ag501-16, ag501-24, wave-8, wave-16, ...) "
                  "or a layout file (docs/layouts.md)");
  sub->add_option("--rig", args->rig,
                  "rig: demo (the built-in default), a rig file (config/rigs/*.json, docs/rig-file.md) or none")
      ->each([args](const std::string&) { args->rig_given = true; });
  sub->add_option("--port", args->port, "TCP port (0: any free port)")->check(CLI::Range(0, 65535));
  sub->add_option("--bind", args->bind, "listen address (default 127.0.0.1; others need a viewer token)");
  sub->add_option("--record", args->record, "record the source into this folder from the start");
  sub->add_option("--targets", args->targets, "biofeedback target set file (docs/biofeedback.md)");
  sub->add_option("--web-root", args->web_root, "folder of the built web client (default web-client/dist)");
  sub->callback([args] { runServe(*args); });
}

}  // namespace emalive::cli
