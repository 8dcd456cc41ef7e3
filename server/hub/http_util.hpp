#pragma once
// HTTP helpers of the hub that need no WebSocket++: static-file path resolution (no listing, no
// escape from the root), content types, query parameters, constant-time token comparison.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace emalive::server {

// Percent-decodes s; nullopt on a malformed escape or a decoded NUL byte.
std::optional<std::string> percentDecode(std::string_view s);

// The path part of a request target ("/a/b?x=1" → "/a/b").
std::string_view targetPath(std::string_view target);
// The decoded value of query parameter `name` in a request target, if present.
std::optional<std::string> queryParam(std::string_view target, std::string_view name);

// Maps a request target to a regular file inside root: "/" → root/index.html; a folder →
// its index.html. nullopt when the path is malformed, has a ".." or hidden segment, leaves the
// root (also through symbolic links) or names no regular file.
std::optional<std::filesystem::path> resolveStaticFile(const std::filesystem::path& root,
                                                       std::string_view target);

// Content-Type by file extension (application/octet-stream when unknown).
const char* contentTypeFor(const std::filesystem::path& file);

// Compares secrets in time independent of where they differ (length leaks, content does not).
bool constantTimeEquals(std::string_view a, std::string_view b);

// The host name of a Host header or an origin ("http://Name:8080" or "name:8080" → "name";
// "[::1]:8080" → "[::1]"), lower case; empty when malformed.
std::string hostName(std::string_view host_or_origin);

// A Host header value parsed strictly (RFC 9110 7.2, RFC 3986 3.2.2): exactly one
// `host [":" port]` where host is a DNS name (labels of letters, digits and '-', at most 63
// characters, not starting or ending with '-'), a dotted IPv4 address of four octets 0-255, or
// a bracketed IPv6 address; port 1-65535. nullopt for anything else: "[evil.example]",
// "999.999.999.999", "127.0.0.1:80@evil.example", two headers joined by ", ", whitespace.
struct HostHeader {
  enum class Kind { Name, Ipv4, Ipv6 };
  Kind kind = Kind::Name;
  std::string host;  // lower case; an IPv6 address keeps its brackets
  int port = 0;      // 0: none given
};
std::optional<HostHeader> parseHostHeader(std::string_view value);

// DNS-rebinding guard (docs/security.md): a request's Host must parse (parseHostHeader) and be
// an IP literal, "localhost", or the host of one of the allowed origins. A hostile page can only
// reach a loopback server under a DNS name it controls, so requests naming such a name are
// refused.
bool hostAllowed(std::string_view host_header, const std::vector<std::string>& allowed_origins);

}  // namespace emalive::server
