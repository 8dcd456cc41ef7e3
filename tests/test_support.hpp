#pragma once
// Helpers shared by the tests: where the reference data is, fresh temporary folders, the built
// `emalive` binary.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

namespace emalive::test {

// ../shared/data beside the project root, or $EMALIVE_SHARED_DATA. Empty path when absent.
inline std::filesystem::path sharedDataDir() {
  if (const char* env = std::getenv("EMALIVE_SHARED_DATA"); env && *env) return env;
  std::filesystem::path p = EMALIVE_SHARED_DATA_DIR;
  if (std::filesystem::is_directory(p)) return std::filesystem::canonical(p);
  return {};
}

inline std::filesystem::path sourceDir() { return EMALIVE_SOURCE_DIR; }
inline std::filesystem::path binaryDir() { return EMALIVE_BINARY_DIR; }
inline std::filesystem::path emaliveBinary() { return binaryDir() / "server/cli/emalive"; }

// A new empty folder under the system temp dir, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("emalive-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace emalive::test

// Skips the current test with a message when ../shared/data (or a file in it) is absent.
#define EMALIVE_REQUIRE_SHARED_FILE(relpath)                                              \
  do {                                                                                    \
    if (::emalive::test::sharedDataDir().empty() ||                                       \
        !std::filesystem::exists(::emalive::test::sharedDataDir() / (relpath)))           \
      GTEST_SKIP() << "reference data " << (relpath) << " not found beside the project "  \
                   << "(../shared/data); skipping";                                       \
  } while (0)
