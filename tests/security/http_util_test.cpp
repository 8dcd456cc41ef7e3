// The hub's HTTP guards as functions (server/hub/http_util): token comparison, static-file path
// resolution against traversal and symbolic links, and the Host (DNS rebinding) guard. The same
// rules are tried over real sockets by security_serve.py; these pin the edge cases.
#include <gtest/gtest.h>

#include <fstream>

#include "server/hub/auth_backoff.hpp"
#include "server/hub/http_util.hpp"
#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

namespace fs = std::filesystem;

TEST(ConstantTimeEquals, IsEqualityOfContentAndLength) {
  EXPECT_TRUE(constantTimeEquals("", ""));
  EXPECT_TRUE(constantTimeEquals("viewer-token-0123456789", "viewer-token-0123456789"));
  EXPECT_FALSE(constantTimeEquals("viewer-token-0123456789", "Viewer-token-0123456789"));  // first byte
  EXPECT_FALSE(constantTimeEquals("viewer-token-0123456789", "viewer-token-012345678A"));  // last byte
  EXPECT_FALSE(constantTimeEquals("viewer-token-0123456789", "viewer-token-012345678"));   // prefix
  EXPECT_FALSE(constantTimeEquals("viewer-token-012345678", "viewer-token-0123456789"));
  EXPECT_FALSE(constantTimeEquals("", "x"));
  // Differences that cancel out in a sum or in a single-bit check must still count.
  EXPECT_FALSE(constantTimeEquals("ab", "ba"));
  EXPECT_FALSE(constantTimeEquals(std::string("a\0b", 3), std::string("a\0c", 3)));
  EXPECT_TRUE(constantTimeEquals(std::string("a\0b", 3), std::string("a\0b", 3)));
  EXPECT_FALSE(constantTimeEquals("\x80", "\x00"));
}

class StaticRoot : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = dir_.path() / "www";
    fs::create_directories(root_ / "sub" / "deeper");
    write(root_ / "index.html", "index");
    write(root_ / "sub" / "file.txt", "file");
    write(root_ / ".hidden", "hidden");
    write(dir_.path() / "secret.txt", "secret");
    fs::create_symlink(dir_.path() / "secret.txt", root_ / "link.txt");
    fs::create_symlink(dir_.path(), root_ / "out");
    fs::create_symlink(root_ / "sub" / "file.txt", root_ / "inner_link.txt");
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  std::optional<fs::path> resolve(const std::string& target) { return resolveStaticFile(root_, target); }

  test::TempDir dir_;
  fs::path root_;
};

TEST_F(StaticRoot, ServesFilesInsideTheRoot) {
  EXPECT_EQ(resolve("/"), fs::canonical(root_ / "index.html"));
  EXPECT_EQ(resolve("/sub/file.txt?x=1#frag"), fs::canonical(root_ / "sub" / "file.txt"));
  EXPECT_EQ(resolve("/sub//file.txt"), fs::canonical(root_ / "sub" / "file.txt"));
  EXPECT_EQ(resolve("/sub/file%2etxt"), fs::canonical(root_ / "sub" / "file.txt"));
  EXPECT_EQ(resolve("/inner_link.txt"), fs::canonical(root_ / "sub" / "file.txt"));  // a link staying inside
}

TEST_F(StaticRoot, RefusesEveryWayOut) {
  for (const char* t : {"/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt", "/sub/..%2f..%2fsecret.txt",
                        "/sub/%2e%2e/%2e%2e/secret.txt", "/..%5csecret.txt", "/..\\secret.txt", "/link.txt",
                        "/out/secret.txt", "/out", "/index.html%00", "/%00", "/.hidden", "/sub/./file.txt",
                        "secret.txt", "", "http://x/../secret.txt", "/%", "/%2", "/%zz", "/%252e%252e/secret.txt"})
    EXPECT_FALSE(resolve(t).has_value()) << t;
  const std::string abs = (dir_.path() / "secret.txt").string();
  EXPECT_FALSE(resolve(abs).has_value());  // an absolute path is taken relative to the root
}

TEST_F(StaticRoot, ListsNoFolder) {
  EXPECT_FALSE(resolve("/sub/").has_value());         // no index.html: nothing, never a listing
  EXPECT_FALSE(resolve("/sub/deeper").has_value());
}

TEST(HostGuard, NamesTheHost) {
  EXPECT_EQ(hostName("127.0.0.1:8080"), "127.0.0.1");
  EXPECT_EQ(hostName("LocalHost"), "localhost");
  EXPECT_EQ(hostName("[::1]:8080"), "[::1]");
  EXPECT_EQ(hostName("https://EMA.example.org"), "ema.example.org");
  EXPECT_EQ(hostName("http://ema.example.org:8443/path"), "ema.example.org");
  EXPECT_EQ(hostName("[::1"), "");
  EXPECT_EQ(hostName("[::1]x"), "");
  EXPECT_EQ(hostName("a b"), "");
}

TEST(HostGuard, AllowsIpLiteralsLocalhostAndOriginHostsOnly) {
  const std::vector<std::string> origins = {"https://ema.example.org"};
  for (const char* ok : {"127.0.0.1:8080", "127.0.0.1", "10.1.2.3:80", "localhost:8080", "[::1]:8080",
                         "[fe80::1]", "ema.example.org", "EMA.example.org:443"})
    EXPECT_TRUE(hostAllowed(ok, origins)) << ok;
  for (const char* bad : {"", "evil.example.com:8080", "127.0.0.1.evil.com", "1.2.3", "1.2.3.4.5", "1234.1.1.1",
                          "localhost.evil.com", "example.org", ":8080"})
    EXPECT_FALSE(hostAllowed(bad, origins)) << bad;
}

using BackoffClock = AuthBackoff::Clock;

TEST(AuthBackoff, FiveFreeFailuresThenWaitsThatDoubleUpToAMinute) {
  AuthBackoff b;
  const BackoffClock::time_point t0{};
  for (int i = 0; i < AuthBackoff::kFreeFailures - 1; ++i) {
    b.failed("10.0.0.9", t0);
    EXPECT_EQ(b.waitS("10.0.0.9", t0), 0.0) << i;
  }
  b.failed("10.0.0.9", t0);  // the 5th
  EXPECT_DOUBLE_EQ(b.waitS("10.0.0.9", t0), 1.0);
  EXPECT_EQ(b.waitS("10.0.0.10", t0), 0.0) << "another address is not affected";
  auto t = t0 + std::chrono::seconds(1);
  EXPECT_EQ(b.waitS("10.0.0.9", t), 0.0);
  b.failed("10.0.0.9", t);
  EXPECT_DOUBLE_EQ(b.waitS("10.0.0.9", t), 2.0);
  for (int i = 0; i < 20; ++i) b.failed("10.0.0.9", t);
  EXPECT_DOUBLE_EQ(b.waitS("10.0.0.9", t), AuthBackoff::kMaxWaitS);
  EXPECT_EQ(b.failuresTotal(), 26u);
  b.succeeded("10.0.0.9");
  EXPECT_EQ(b.waitS("10.0.0.9", t), 0.0) << "a right token resets the address";
}

TEST(AuthBackoff, RemembersABoundedNumberOfAddresses) {
  AuthBackoff b;
  BackoffClock::time_point t{};
  for (std::size_t i = 0; i < AuthBackoff::kMaxAddresses + 100; ++i) {
    t += std::chrono::milliseconds(1);
    b.failed("a" + std::to_string(i), t);
  }
  EXPECT_LE(b.addresses(), AuthBackoff::kMaxAddresses);
  for (int i = 0; i < AuthBackoff::kFreeFailures; ++i) b.failed("latest", t);
  EXPECT_GT(b.waitS("latest", t), 0.0);
}

// The probe's spellings (issue 14) and their neighbours: one host[:port], nothing else.
TEST(HostGuard, ParsesTheHostHeaderStrictly) {
  for (const char* bad : {"[evil.example]", "[evil.example]:8080", "999.999.999.999", "256.1.1.1", "01.2.3.4",
                          "127.0.0.1:8080@evil.example", "127.0.0.1:8080, evil.example", "127.0.0.1, 127.0.0.1",
                          "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0.1:80:80", "127.0.0.1:+80",
                          " 127.0.0.1", "127.0.0.1 ", "user@127.0.0.1", "evil.example/", "-a.example", "a-.example",
                          "a..example", "example.", "", "[::1", "[::1]x", "[::1]:", "[fe80::1%25eth0]", "1.2.3",
                          "a_b.example", "\x7f.example"})
    EXPECT_FALSE(parseHostHeader(bad)) << bad;
  const auto v4 = parseHostHeader("127.0.0.1:8080");
  ASSERT_TRUE(v4);
  EXPECT_EQ(v4->kind, HostHeader::Kind::Ipv4);
  EXPECT_EQ(v4->host, "127.0.0.1");
  EXPECT_EQ(v4->port, 8080);
  const auto v6 = parseHostHeader("[::1]:443");
  ASSERT_TRUE(v6);
  EXPECT_EQ(v6->kind, HostHeader::Kind::Ipv6);
  EXPECT_EQ(v6->host, "[::1]");
  const auto name = parseHostHeader("EMA-pc.Lab.example");
  ASSERT_TRUE(name);
  EXPECT_EQ(name->kind, HostHeader::Kind::Name);
  EXPECT_EQ(name->host, "ema-pc.lab.example");
  EXPECT_EQ(name->port, 0);
  EXPECT_TRUE(parseHostHeader("localhost:65535"));
  EXPECT_TRUE(parseHostHeader("[::ffff:127.0.0.1]"));
  EXPECT_FALSE(hostAllowed("[evil.example]", {}));
  EXPECT_FALSE(hostAllowed("127.0.0.1:8080@evil.example", {}));
}

}  // namespace
}  // namespace emalive::server
