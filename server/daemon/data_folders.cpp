#include "server/daemon/data_folders.hpp"

#include <cstdlib>
#include <system_error>

#ifndef EMALIVE_SOURCE_DIR
#define EMALIVE_SOURCE_DIR "."
#endif

namespace emalive::server {
namespace {

namespace fs = std::filesystem;

bool isDirectory(const fs::path& p) {
  std::error_code ec;
  return !p.empty() && fs::is_directory(p, ec);
}

fs::path fromEnvironment(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? fs::path(v) : fs::path();
}

// The first existing folder of: environment, working directory, installed, source tree.
fs::path firstExisting(const char* env, const fs::path& in_checkout, const fs::path& installed_rel,
                       const fs::path& in_source) {
  if (fs::path e = fromEnvironment(env); !e.empty()) return e;
  if (isDirectory(in_checkout)) return fs::absolute(in_checkout);
  if (const fs::path share = installedShareFolder(); !share.empty() && isDirectory(share / installed_rel))
    return share / installed_rel;
  return in_source;
}

}  // namespace

fs::path installedShareFolderFor(const fs::path& exe) {
  if (exe.parent_path().filename() != "bin") return {};
  const fs::path share = exe.parent_path().parent_path() / "share" / "emalive";
  return isDirectory(share) ? share : fs::path();
}

fs::path installedShareFolder() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : installedShareFolderFor(exe);
}

fs::path defaultWebRoot() {
  return firstExisting("EMALIVE_WEB_ROOT", "web-client/dist", "web", fs::path(EMALIVE_SOURCE_DIR) / "web-client" / "dist");
}

fs::path configFolder() {
  return firstExisting("EMALIVE_CONFIG_DIR", "config", "config", fs::path(EMALIVE_SOURCE_DIR) / "config");
}

fs::path layoutsFolder() {
  if (fs::path e = fromEnvironment("EMALIVE_LAYOUT_DIR"); !e.empty()) return e;
  return configFolder() / "layouts";
}

}  // namespace emalive::server
