#pragma once
// Helpers shared by the tests: where the reference data is, fresh temporary folders, the built
// `emalive` binary.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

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

// The whole file (binary); empty when it cannot be read.
inline std::string readFileBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// s as one POSIX shell word.
inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct CliResult {
  int code = -1;  // exit status; -1 when killed by a signal
  std::string out, err;
};

// Runs the built `emalive` with these arguments (no shell interpretation of them); stdout and
// stderr go through files in dir.
inline CliResult runEmalive(const std::filesystem::path& dir, const std::vector<std::string>& args) {
  std::string cmd = shellQuote(emaliveBinary().string());
  for (const auto& a : args) cmd += " " + shellQuote(a);
  const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
  cmd += " >" + shellQuote(out.string()) + " 2>" + shellQuote(err.string());
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, readFileBytes(out), readFileBytes(err)};
}
inline CliResult runEmalive(const TempDir& dir, const std::vector<std::string>& args) {
  return runEmalive(dir.path(), args);
}

}  // namespace emalive::test

// Skips the current test with a message when ../shared/data (or a file in it) is absent.
#define EMALIVE_REQUIRE_SHARED_FILE(relpath)                                              \
  do {                                                                                    \
    if (::emalive::test::sharedDataDir().empty() ||                                       \
        !std::filesystem::exists(::emalive::test::sharedDataDir() / (relpath)))           \
      GTEST_SKIP() << "reference data " << (relpath) << " not found beside the project "  \
                   << "(../shared/data); skipping";                                       \
  } while (0)
