#include "drivers/source_uri.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

namespace emalive::drivers {
namespace {

using Params = std::map<std::string, std::string>;

[[noreturn]] void fail(std::string_view uri, const std::string& what) {
  throw SourceUriError("bad source URI '" + std::string(uri) + "': " + what);
}

Params parseQuery(std::string_view uri, std::string_view query, const std::set<std::string>& allowed,
                  const std::string& scheme) {
  Params out;
  while (!query.empty()) {
    std::size_t amp = query.find('&');
    std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (item.empty()) continue;
    std::size_t eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0)
      fail(uri, "parameter '" + std::string(item) + "' is not of the form name=value");
    std::string key(item.substr(0, eq));
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(uri, "unknown parameter '" + key + "' (" + scheme + " takes " + list + ")");
    }
    if (out.count(key)) fail(uri, "parameter '" + key + "' given twice");
    out[key] = std::string(item.substr(eq + 1));
  }
  return out;
}

double toDouble(std::string_view uri, const std::string& key, const std::string& v, double lo,
                double hi) {
  char* end = nullptr;
  errno = 0;
  double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d))
    fail(uri, "parameter '" + key + "=" + v + "' is not a number");
  if (d < lo || d > hi)
    fail(uri, "parameter '" + key + "=" + v + "' is out of range [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  return d;
}

long long toInt(std::string_view uri, const std::string& key, const std::string& v, long long lo,
                long long hi, int base = 10) {
  char* end = nullptr;
  errno = 0;
  long long n = std::strtoll(v.c_str(), &end, base);
  if (v.empty() || *end != '\0' || errno != 0)
    fail(uri, "parameter '" + key + "=" + v + "' is not an integer");
  if (n < lo || n > hi)
    fail(uri, "parameter '" + key + "=" + v + "' is out of range [" + std::to_string(lo) + ", " +
                  std::to_string(hi) + "]");
  return n;
}

bool toBool(std::string_view uri, const std::string& key, const std::string& v) {
  if (v == "1" || v == "true" || v == "yes") return true;
  if (v == "0" || v == "false" || v == "no") return false;
  fail(uri, "parameter '" + key + "=" + v + "' is not a boolean (0/1)");
}

std::uint16_t hex16(std::string_view uri, std::string_view what, std::string_view s) {
  if (s.size() != 4 || s.find_first_not_of("0123456789abcdefABCDEF") != std::string_view::npos)
    fail(uri, std::string(what) + " '" + std::string(s) + "' is not 4 hex digits");
  return static_cast<std::uint16_t>(std::strtoul(std::string(s).c_str(), nullptr, 16));
}

// HOST[:PORT] or [V6]:PORT into net (the port keeps its default when absent).
void parseHostPort(std::string_view uri, std::string_view body, const std::string& scheme, NetworkOptions& net) {
  if (body.empty()) fail(uri, scheme + " needs a host (" + scheme + ":HOST[:PORT])");
  std::string_view host = body, port;
  if (body.front() == '[') {
    const std::size_t close = body.find(']');
    if (close == std::string_view::npos) fail(uri, "IPv6 host '" + std::string(body) + "' lacks its ']'");
    host = body.substr(1, close - 1);
    std::string_view after = body.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') fail(uri, "expected ':PORT' after the IPv6 host, found '" + std::string(after) + "'");
      port = after.substr(1);
    }
  } else if (const std::size_t c = body.rfind(':'); c != std::string_view::npos) {
    host = body.substr(0, c);
    port = body.substr(c + 1);
    if (host.find(':') != std::string_view::npos) fail(uri, "an IPv6 host must be in brackets ([::1]:PORT)");
  }
  if (host.empty()) fail(uri, scheme + " needs a host (" + scheme + ":HOST[:PORT])");
  if (host.find_first_of("/?#@ ") != std::string_view::npos) fail(uri, "host '" + std::string(host) + "' is not a host name or address");
  net.host = std::string(host);
  if (body.back() == ':' || (!port.empty() && port.find_first_not_of("0123456789") != std::string_view::npos))
    fail(uri, "port '" + std::string(port) + "' is not a number");
  if (!port.empty()) net.port = static_cast<std::uint16_t>(toInt(uri, "port", std::string(port), 1, 65535));
}

// The connection parameters both network sources take (NET in source_uri.hpp).
const std::set<std::string> kNetParams = {"connect_timeout_ms", "stall_ms", "silence_ms", "max_backoff_ms"};

void parseNetParams(std::string_view uri, Params& p, NetworkOptions& net) {
  auto ms = [&](const char* key, int& out) {
    if (p.count(key)) out = static_cast<int>(toInt(uri, key, p[key], 1, 3600000));
  };
  ms("connect_timeout_ms", net.connect_timeout_ms);
  ms("stall_ms", net.stall_ms);
  ms("silence_ms", net.silence_timeout_ms);
  ms("max_backoff_ms", net.max_backoff_ms);
}

std::set<std::string> withNet(std::set<std::string> own) {
  own.insert(kNetParams.begin(), kNetParams.end());
  return own;
}

}  // namespace

SourceSpec parseSourceUri(std::string_view uri) {
  std::size_t colon = uri.find(':');
  if (colon == std::string_view::npos || colon == 0)
    fail(uri, "missing scheme (replay:, serial:, usb:, synth:, cs5: or rtc3d:)");
  std::string scheme(uri.substr(0, colon));
  std::string_view rest = uri.substr(colon + 1);
  std::size_t q = rest.find('?');
  std::string_view body = rest.substr(0, q);
  std::string_view query = q == std::string_view::npos ? std::string_view{} : rest.substr(q + 1);

  if (scheme == "replay") {
    ReplayOptions o;
    if (body.empty()) fail(uri, "replay needs a file path (replay:PATH.amp)");
    o.path = std::string(body);
    Params p = parseQuery(uri, query, {"speed", "loop", "start", "rate"}, scheme);
    if (p.count("speed")) o.speed = toDouble(uri, "speed", p["speed"], 0.0, 1000.0);
    if (p.count("loop")) o.loop = toBool(uri, "loop", p["loop"]);
    if (p.count("start")) o.start_s = toDouble(uri, "start", p["start"], 0.0, 1e9);
    if (p.count("rate")) o.rate_hz = toDouble(uri, "rate", p["rate"], 0.001, 1e6);
    return o;
  }
  if (scheme == "serial") {
    SerialOptions o;
    if (body.empty()) fail(uri, "serial needs a device path (serial:/dev/ttyUSB0)");
    o.device = std::string(body);
    Params p = parseQuery(uri, query, {"baud", "flow", "stall_ms", "max_backoff_ms"}, scheme);
    if (p.count("baud")) o.baud = static_cast<unsigned>(toInt(uri, "baud", p["baud"], 50, 20000000));
    if (p.count("flow")) {
      const std::string& f = p["flow"];
      if (f == "none") o.flow = FlowControl::None;
      else if (f == "hardware" || f == "rtscts") o.flow = FlowControl::Hardware;
      else if (f == "software" || f == "xonxoff") o.flow = FlowControl::Software;
      else fail(uri, "parameter 'flow=" + f + "' is not none, hardware or software");
    }
    if (p.count("stall_ms")) o.stall_ms = static_cast<int>(toInt(uri, "stall_ms", p["stall_ms"], 1, 3600000));
    if (p.count("max_backoff_ms"))
      o.max_backoff_ms = static_cast<int>(toInt(uri, "max_backoff_ms", p["max_backoff_ms"], 1, 3600000));
    return o;
  }
  if (scheme == "usb") {
    UsbOptions o;
    std::size_t c2 = body.find(':');
    if (c2 == std::string_view::npos) fail(uri, "usb needs VID:PID (usb:1234:abcd)");
    o.vid = hex16(uri, "vendor id", body.substr(0, c2));
    o.pid = hex16(uri, "product id", body.substr(c2 + 1));
    Params p = parseQuery(uri, query,
                          {"serial", "interface", "endpoint", "transfers", "size", "stall_ms", "poll_ms"},
                          scheme);
    if (p.count("serial")) o.serial = p["serial"];
    if (p.count("interface"))
      o.interface_number = static_cast<int>(toInt(uri, "interface", p["interface"], 0, 255));
    if (p.count("endpoint")) {
      long long ep = toInt(uri, "endpoint", p["endpoint"], 0, 255, 0);
      if ((ep & 0x80) == 0 || (ep & 0x70) != 0)
        fail(uri, "parameter 'endpoint=" + p["endpoint"] + "' is not an IN endpoint address (0x81..0x8f)");
      o.endpoint = static_cast<std::uint8_t>(ep);
    }
    if (p.count("transfers")) o.transfers = static_cast<int>(toInt(uri, "transfers", p["transfers"], 1, 64));
    if (p.count("size")) o.transfer_size = static_cast<int>(toInt(uri, "size", p["size"], 64, 1 << 22));
    if (p.count("stall_ms")) o.stall_ms = static_cast<int>(toInt(uri, "stall_ms", p["stall_ms"], 1, 3600000));
    if (p.count("poll_ms")) o.poll_ms = static_cast<int>(toInt(uri, "poll_ms", p["poll_ms"], 1, 3600000));
    return o;
  }
  if (scheme == "synth") {
    SynthOptions o;
    // synth:seed=1&noise=0.01 (no path); synth:?seed=1 is accepted too.
    std::string_view params = body.empty() ? query : rest;
    if (!body.empty() && q != std::string_view::npos)
      fail(uri, "synth takes parameters only (synth:seed=1&noise=0.01)");
    Params p = parseQuery(uri, params, {"seed", "noise", "rate", "speed", "layout"}, scheme);
    if (p.count("seed"))
      o.seed = static_cast<std::uint64_t>(toInt(uri, "seed", p["seed"], 0, 0x7FFFFFFFFFFFFFFFLL));
    if (p.count("noise")) o.noise = toDouble(uri, "noise", p["noise"], 0.0, 10.0);
    if (p.count("layout")) {
      if (p["layout"].empty()) fail(uri, "parameter 'layout=' is empty");
      o.layout = p["layout"];
    }
    if (p.count("rate")) o.rate_hz = toDouble(uri, "rate", p["rate"], 0.001, 1e6);
    if (p.count("speed")) o.speed = toDouble(uri, "speed", p["speed"], 0.0, 1000.0);
    return o;
  }
  if (scheme == "cs5") {
    Cs5Options o;
    parseHostPort(uri, body, scheme, o.net);
    Params p = parseQuery(uri, query, withNet({"poll_hz", "use", "rate"}), scheme);
    parseNetParams(uri, p, o.net);
    if (p.count("poll_hz")) o.poll_hz = toDouble(uri, "poll_hz", p["poll_hz"], 1.0, 20000.0);
    if (p.count("use")) {
      const std::string& u = p["use"];
      if (u == "amplitudes") o.use = Cs5Use::Amplitudes;
      else if (u == "positions") o.use = Cs5Use::Positions;
      else fail(uri, "parameter 'use=" + u + "' is not amplitudes or positions");
    }
    if (p.count("rate")) o.rate_hz = toDouble(uri, "rate", p["rate"], 1.0, 10000.0);
    return o;
  }
  if (scheme == "rtc3d") {
    Rtc3dOptions o;
    parseHostPort(uri, body, scheme, o.net);
    Params p = parseQuery(uri, query, withNet({"frequency"}), scheme);
    parseNetParams(uri, p, o.net);
    if (p.count("frequency")) o.frequency_hz = toDouble(uri, "frequency", p["frequency"], 1.0, 10000.0);
    return o;
  }
  fail(uri, "unknown scheme '" + scheme + ":' (expected replay:, serial:, usb:, synth:, cs5: or rtc3d:)");
}

}  // namespace emalive::drivers
