#include "server/hub/http_util.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <cstring>

namespace emalive::server {
namespace {

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::optional<std::string> percentDecode(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '%') {
      if (i + 2 >= s.size()) return std::nullopt;  // needs two hex digits after '%'
      const int hi = hexValue(s[i + 1]), lo = hexValue(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    } else if (c == '+') {
      c = ' ';
    }
    if (c == '\0') return std::nullopt;
    out += c;
  }
  return out;
}

std::string_view targetPath(std::string_view target) {
  const auto q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

std::optional<std::string> queryParam(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view query = target.substr(q + 1);
  if (const auto h = query.find('#'); h != std::string_view::npos) query = query.substr(0, h);
  while (!query.empty()) {
    const auto amp = query.find('&');
    std::string_view pair = query.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name)
      return eq == std::string_view::npos ? std::optional<std::string>("")
                                          : percentDecode(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    query = query.substr(amp + 1);
  }
  return std::nullopt;
}

std::optional<std::filesystem::path> resolveStaticFile(const std::filesystem::path& root,
                                                       std::string_view target) {
  namespace fs = std::filesystem;
  auto decoded = percentDecode(targetPath(target));
  if (!decoded || decoded->empty() || (*decoded)[0] != '/') return std::nullopt;
  if (decoded->find('\\') != std::string::npos) return std::nullopt;
  fs::path rel;
  std::string_view rest = *decoded;
  while (!rest.empty()) {
    const auto slash = rest.find('/');
    std::string_view seg = rest.substr(0, slash);
    rest = slash == std::string_view::npos ? std::string_view{} : rest.substr(slash + 1);
    if (seg.empty()) continue;
    if (seg[0] == '.') return std::nullopt;  // "..", "." and hidden files
    rel /= std::string(seg);
  }
  std::error_code ec;
  const fs::path canon_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  fs::path file = canon_root / rel;
  if (fs::is_directory(file, ec)) file /= "index.html";
  const fs::path canon = fs::canonical(file, ec);
  if (ec || !fs::is_regular_file(canon, ec)) return std::nullopt;
  // Inside the root also after following symbolic links.
  const std::string r = canon_root.string() + "/", c = canon.string();
  if (c.compare(0, r.size(), r) != 0) return std::nullopt;
  return canon;
}

const char* contentTypeFor(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".wasm") return "application/wasm";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  if (ext == ".glb") return "model/gltf-binary";
  if (ext == ".bin") return "application/octet-stream";
  return "application/octet-stream";
}

bool constantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  volatile unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff = diff | static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::string hostName(std::string_view s) {
  if (const auto scheme = s.find("://"); scheme != std::string_view::npos) s = s.substr(scheme + 3);
  s = s.substr(0, s.find_first_of("/?#"));
  std::string_view name;
  if (!s.empty() && s[0] == '[') {
    const auto close = s.find(']');
    if (close == std::string_view::npos) return "";
    name = s.substr(0, close + 1);
    s = s.substr(close + 1);
    if (!s.empty() && s[0] != ':') return "";
  } else {
    name = s.substr(0, s.find(':'));
  }
  std::string out;
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= ' ' || u >= 0x7f) return "";
    out += static_cast<char>(std::tolower(u));
  }
  return out;
}

namespace {

bool isDnsName(std::string_view s) {
  if (s.empty() || s.size() > 253) return false;
  std::size_t label = 0;
  char prev = '.';
  for (char c : s) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (c == '.') {
      if (label == 0 || prev == '-') return false;
      label = 0;
    } else if (alnum || c == '-') {
      if ((label == 0 && c == '-') || ++label > 63) return false;
    } else {
      return false;
    }
    prev = c;
  }
  return label > 0 && prev != '-';  // no empty last label (a trailing dot is refused too)
}

// Four decimal octets 0-255 without leading zeros (inet_pton's rule: "010" is not 8 or 10).
bool isIpv4Literal(std::string_view s) {
  int parts = 0;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t dot = std::min(s.find('.', at), s.size());
    const std::string_view octet = s.substr(at, dot - at);
    if (octet.empty() || octet.size() > 3 || (octet.size() > 1 && octet[0] == '0')) return false;
    int v = 0;
    for (char c : octet) {
      if (c < '0' || c > '9') return false;
      v = v * 10 + (c - '0');
    }
    if (v > 255) return false;
    ++parts;
    at = dot + 1;
  }
  return parts == 4;
}

bool isIpv6Literal(std::string_view inside) {
  if (inside.empty() || inside.size() > 45) return false;
  in6_addr addr{};
  return inet_pton(AF_INET6, std::string(inside).c_str(), &addr) == 1;
}

bool allDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

std::optional<HostHeader> parseHostHeader(std::string_view v) {
  HostHeader h;
  std::string_view port;
  if (!v.empty() && v[0] == '[') {
    const auto close = v.find(']');
    if (close == std::string_view::npos || !isIpv6Literal(v.substr(1, close - 1))) return std::nullopt;
    h.kind = HostHeader::Kind::Ipv6;
    h.host = std::string(v.substr(0, close + 1));
    v = v.substr(close + 1);
    if (!v.empty()) {
      if (v[0] != ':') return std::nullopt;
      port = v.substr(1);
      if (port.empty()) return std::nullopt;
    }
  } else {
    const auto colon = v.find(':');
    const std::string_view name = v.substr(0, colon);
    if (colon != std::string_view::npos) {
      port = v.substr(colon + 1);
      if (port.empty()) return std::nullopt;
    }
    if (isIpv4Literal(name)) h.kind = HostHeader::Kind::Ipv4;
    else if (isDnsName(name) && !allDigits(name.substr(name.rfind('.') + 1))) h.kind = HostHeader::Kind::Name;
    else return std::nullopt;  // also "1.2.3" and "999.999.999.999": numeric, but no address
    h.host = std::string(name);
  }
  if (!port.empty()) {
    if (!allDigits(port) || port.size() > 5) return std::nullopt;
    const int p = std::stoi(std::string(port));
    if (p < 1 || p > 65535) return std::nullopt;
    h.port = p;
  }
  for (char& c : h.host) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return h;
}

bool hostAllowed(std::string_view host_header, const std::vector<std::string>& allowed_origins) {
  const std::optional<HostHeader> h = parseHostHeader(host_header);
  if (!h) return false;
  if (h->kind != HostHeader::Kind::Name || h->host == "localhost") return true;
  for (const auto& o : allowed_origins)
    if (hostName(o) == h->host) return true;
  return false;
}

}  // namespace emalive::server
