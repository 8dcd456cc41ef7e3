#pragma once
// A kernel pseudo-terminal pair for serial tests: the test writes device-link bytes on the
// master, the source under test opens the slave through a symlink (so the "port" can vanish and
// come back at the same path, as a USB-serial adapter does).
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace emalive::test {

class PtyPair {
 public:
  PtyPair() {
    int slave = -1;
    if (openpty(&master_, &slave, nullptr, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    slave_path_ = ttyname(slave);
    ::close(slave);  // the source under test opens it by path
  }
  ~PtyPair() { close(); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  void close() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  // Writes all bytes (blocking while the slave side's buffer is full).
  void write(const std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      ssize_t w = ::write(master_, p, n);
      if (w <= 0) throw std::runtime_error("write to PTY master failed");
      p += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  const std::string& slavePath() const { return slave_path_; }
  int master() const { return master_; }

  // Points link at this pair's slave (atomically replacing an existing link).
  void linkAs(const std::filesystem::path& link) const {
    std::filesystem::path tmp = link;
    tmp += ".new";
    std::filesystem::remove(tmp);
    std::filesystem::create_symlink(slave_path_, tmp);
    std::filesystem::rename(tmp, link);
  }

 private:
  int master_ = -1;
  std::string slave_path_;
};

}  // namespace emalive::test
