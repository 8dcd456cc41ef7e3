// Where the program finds its viewer and config folder (server/daemon/data_folders.hpp): the
// environment first, then the working directory's checkout folders, then (for an installed
// program) <prefix>/share/emalive, then the source tree it was built from.
#include "server/daemon/data_folders.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "tests/test_support.hpp"

namespace emalive::server {
namespace {

namespace fs = std::filesystem;

// Runs the test in a fresh empty working directory without the lookup's variables, and puts
// both back after.
class DataFolders : public ::testing::Test {
 protected:
  void SetUp() override {
    old_cwd_ = fs::current_path();
    root_ = fs::temp_directory_path() / ("emalive-data-folders-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "cwd");
    fs::current_path(root_ / "cwd");
    for (const char* v : kVariables) {
      if (const char* old = std::getenv(v)) saved_.push_back({v, old});
      unsetenv(v);
    }
  }
  void TearDown() override {
    fs::current_path(old_cwd_);
    fs::remove_all(root_);
    for (const char* v : kVariables) unsetenv(v);
    for (const auto& [k, v] : saved_) setenv(k.c_str(), v.c_str(), 1);
  }
  static constexpr const char* kVariables[] = {"EMALIVE_WEB_ROOT", "EMALIVE_CONFIG_DIR", "EMALIVE_LAYOUT_DIR"};
  fs::path old_cwd_, root_;
  std::vector<std::pair<std::string, std::string>> saved_;
};

TEST_F(DataFolders, WithoutAnythingElseTheSourceTreeIsUsed) {
  EXPECT_EQ(configFolder(), test::sourceDir() / "config");
  EXPECT_EQ(layoutsFolder(), test::sourceDir() / "config" / "layouts");
  EXPECT_EQ(defaultWebRoot(), test::sourceDir() / "web-client" / "dist");
}

TEST_F(DataFolders, TheWorkingDirectorysCheckoutFoldersComeBeforeTheSourceTree) {
  fs::create_directories("config/layouts");
  fs::create_directories("web-client/dist");
  EXPECT_EQ(configFolder(), root_ / "cwd" / "config");
  EXPECT_EQ(layoutsFolder(), root_ / "cwd" / "config" / "layouts");
  EXPECT_EQ(defaultWebRoot(), root_ / "cwd" / "web-client" / "dist");
}

TEST_F(DataFolders, TheEnvironmentComesFirst) {
  fs::create_directories("config");
  setenv("EMALIVE_CONFIG_DIR", "/somewhere/config", 1);
  setenv("EMALIVE_WEB_ROOT", "/somewhere/web", 1);
  EXPECT_EQ(configFolder(), fs::path("/somewhere/config"));
  EXPECT_EQ(layoutsFolder(), fs::path("/somewhere/config/layouts"));
  EXPECT_EQ(defaultWebRoot(), fs::path("/somewhere/web"));
  setenv("EMALIVE_LAYOUT_DIR", "/elsewhere/layouts", 1);
  EXPECT_EQ(layoutsFolder(), fs::path("/elsewhere/layouts"));
}

TEST_F(DataFolders, AnInstalledProgramFindsTheShareFolderBesideItsBinFolder) {
  const fs::path prefix = root_ / "usr";
  fs::create_directories(prefix / "bin");
  EXPECT_EQ(installedShareFolderFor(prefix / "bin" / "emalive"), fs::path()) << "no share folder yet";
  fs::create_directories(prefix / "share" / "emalive");
  EXPECT_EQ(installedShareFolderFor(prefix / "bin" / "emalive"), prefix / "share" / "emalive");
  // A program that is not in a bin folder (a build tree) has none.
  EXPECT_EQ(installedShareFolderFor(prefix / "share" / "emalive"), fs::path());
  // The test binary itself lives in the build tree.
  EXPECT_EQ(installedShareFolder(), fs::path());
}

}  // namespace
}  // namespace emalive::server
