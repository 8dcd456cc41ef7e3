// ws_load_client: N WebSocket clients of `emalive serve` in one thread (epoll), cheap enough that
// on these 2-core machines the load generator does not steal the server's time the way a
// Python client does. Each client subscribes to the binary coils (and client 0, with --mesh, to
// the int16 mesh too), reads everything, and for every coils message records
//   server: t_sent - t_received   (device frame in -> handed to the socket, the server's clocks)
//   e2e:    receive time - t_received (plus loopback and this client)
// Prints one JSON line: per-client frames, first/last seq, and p50/p99 of both, in ms.
//   ws_load_client PORT CLIENTS SECONDS [--mesh]
// A minimal RFC 6455 client: fixed handshake key, masked client frames, unfragmented server
// frames (emalive sends no fragments), control frames skipped.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

double wallS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

struct Client {
  int fd = -1;
  bool upgraded = false;
  std::string in;
  std::uint64_t frames = 0, first_seq = 0, last_seq = 0;
};

void sendMasked(int fd, const std::string& text) {
  std::string f;
  f.push_back(static_cast<char>(0x81));
  const std::size_t n = text.size();
  if (n < 126) {
    f.push_back(static_cast<char>(0x80 | n));
  } else {
    f.push_back(static_cast<char>(0x80 | 126));
    f.push_back(static_cast<char>(n >> 8));
    f.push_back(static_cast<char>(n & 0xFF));
  }
  const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
  f.append(reinterpret_cast<const char*>(mask), 4);
  for (std::size_t i = 0; i < n; ++i) f.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
  if (::send(fd, f.data(), f.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(f.size())) std::perror("send");
}

double pct(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k] * 1e3;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: ws_load_client PORT CLIENTS SECONDS [--mesh]\n");
    return 2;
  }
  const int port = std::atoi(argv[1]), n = std::atoi(argv[2]);
  const double seconds = std::atof(argv[3]);
  const bool mesh = argc > 4 && std::string(argv[4]) == "--mesh";
  std::vector<Client> clients(static_cast<std::size_t>(n));
  const int ep = epoll_create1(0);
  for (int i = 0; i < n; ++i) {
    Client& c = clients[static_cast<std::size_t>(i)];
    c.fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(c.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      std::perror("connect");
      return 1;
    }
    int one = 1;
    setsockopt(c.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    const std::string req = "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                            "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                            "Sec-WebSocket-Version: 13\r\n\r\n";
    ::send(c.fd, req.data(), req.size(), MSG_NOSIGNAL);
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.u32 = static_cast<std::uint32_t>(i);
    epoll_ctl(ep, EPOLL_CTL_ADD, c.fd, &e);
  }
  std::vector<double> server_lat, e2e_lat;
  server_lat.reserve(1 << 20);
  e2e_lat.reserve(1 << 20);
  const double t_end = wallS() + seconds + 1.0, t_measure = wallS() + 1.0;  // 1 s to settle
  std::vector<char> buf(1 << 20);
  epoll_event events[64];
  while (wallS() < t_end) {
    const int k = epoll_wait(ep, events, 64, 100);
    for (int j = 0; j < k; ++j) {
      Client& c = clients[events[j].data.u32];
      const ssize_t r = ::recv(c.fd, buf.data(), buf.size(), 0);
      if (r <= 0) continue;
      const double now = wallS();
      c.in.append(buf.data(), static_cast<std::size_t>(r));
      if (!c.upgraded) {
        const std::size_t end = c.in.find("\r\n\r\n");
        if (end == std::string::npos) continue;
        c.upgraded = true;
        c.in.erase(0, end + 4);
        const std::string streams = mesh && &c == &clients[0] ? "[\"coils\",\"mesh\"]" : "[\"coils\"]";
        sendMasked(c.fd, "{\"type\":\"subscribe\",\"streams\":" + streams + ",\"format\":\"binary\",\"mesh_encoding\":\"int16\"}");
      }
      std::size_t at = 0;
      for (;;) {
        if (c.in.size() - at < 2) break;
        const auto* p = reinterpret_cast<const unsigned char*>(c.in.data() + at);
        std::uint64_t len = p[1] & 0x7F;
        std::size_t head = 2;
        if (len == 126) {
          if (c.in.size() - at < 4) break;
          len = (std::uint64_t(p[2]) << 8) | p[3];
          head = 4;
        } else if (len == 127) {
          if (c.in.size() - at < 10) break;
          len = 0;
          for (int b = 0; b < 8; ++b) len = (len << 8) | p[2 + b];
          head = 10;
        }
        if (c.in.size() - at < head + len) break;
        const unsigned char* payload = p + head;
        const int opcode = p[0] & 0x0F;
        if (opcode == 2 && len >= 48 && payload[0] == 1) {  // binary coils: the 48-byte header
          std::uint64_t seq;
          double t_rec, t_sent;
          std::memcpy(&seq, payload + 8, 8);
          std::memcpy(&t_rec, payload + 24, 8);
          std::memcpy(&t_sent, payload + 40, 8);
          if (now >= t_measure) {
            server_lat.push_back(t_sent - t_rec);
            e2e_lat.push_back(now - t_rec);
            if (c.frames == 0) c.first_seq = seq;
            c.last_seq = seq;
            ++c.frames;
          }
        }
        at += head + len;
      }
      c.in.erase(0, at);
    }
  }
  std::uint64_t frames = 0, span = 0;
  for (const Client& c : clients) {
    frames += c.frames;
    if (c.frames) span += c.last_seq - c.first_seq + 1;
    ::close(c.fd);
  }
  std::printf("{\"clients\":%d,\"frames\":%llu,\"span\":%llu,\"server_p50_ms\":%.4f,\"server_p99_ms\":%.4f,"
              "\"e2e_p50_ms\":%.4f,\"e2e_p99_ms\":%.4f}\n",
              n, static_cast<unsigned long long>(frames), static_cast<unsigned long long>(span), pct(server_lat, 0.5),
              pct(server_lat, 0.99), pct(e2e_lat, 0.5), pct(e2e_lat, 0.99));
  return 0;
}
