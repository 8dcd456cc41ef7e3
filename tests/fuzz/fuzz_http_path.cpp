// Fuzz target: the hub's HTTP request-target handling (server/hub/http_util). The input is a
// request target as a client sends it. Checked contracts (std::abort on a breach):
//   - percentDecode never returns a NUL byte;
//   - targetPath is a prefix of the target;
//   - resolveStaticFile returns only a regular file inside the root (after resolving symbolic
//     links), never one in a hidden folder or the file outside the root that a symbolic link in
//     the root points at.
// The root is a small tree made once per process in a temporary folder, with a hidden file, a
// nested index.html and a symbolic link leading out of the root.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "server/hub/http_util.hpp"

namespace fs = std::filesystem;

namespace {

struct Tree {
  fs::path base, root;
  Tree() {
    base = fs::temp_directory_path() / ("emalive-fuzz-http-" + std::to_string(::getpid()));
    root = base / "root";
    fs::create_directories(root / "assets" / "sub");
    fs::create_directories(root / ".git");
    std::ofstream(root / "index.html") << "<html>";
    std::ofstream(root / "assets" / "app.js") << "x";
    std::ofstream(root / "assets" / "sub" / "index.html") << "<html>";
    std::ofstream(root / ".git" / "config") << "secret";
    std::ofstream(root / ".env") << "secret";
    std::ofstream(base / "outside.txt") << "secret";
    std::error_code ec;
    fs::create_symlink(base / "outside.txt", root / "link.txt", ec);
    fs::create_directory_symlink(base, root / "up", ec);
    root = fs::canonical(root);
  }
  ~Tree() {
    std::error_code ec;
    fs::remove_all(base, ec);
  }
};

bool insideRoot(const fs::path& root, const fs::path& file) {
  std::error_code ec;
  const fs::path real = fs::canonical(file, ec);
  if (ec) return false;
  const std::string r = root.string() + "/", f = real.string();
  return f.compare(0, r.size(), r) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Tree tree;
  using namespace emalive::server;
  const std::string_view target(reinterpret_cast<const char*>(data), size);

  if (auto d = percentDecode(target))
    if (d->find('\0') != std::string::npos) std::abort();
  const std::string_view path = targetPath(target);
  if (path.size() > target.size() || target.substr(0, path.size()) != path) std::abort();
  (void)queryParam(target, "token");

  if (auto file = resolveStaticFile(tree.root, target)) {
    if (!fs::is_regular_file(*file) || !insideRoot(tree.root, *file)) std::abort();
    const std::string rel = fs::canonical(*file).lexically_relative(tree.root).string();
    if (rel.empty() || rel[0] == '.' || rel.find("/.") != std::string::npos) std::abort();
  }
  return 0;
}
