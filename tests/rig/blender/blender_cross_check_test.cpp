// Our rig against Blender's (tests/rig/blender/cross_check.py): the same NURBS + hooks + spline
// IK + envelope rig built through bpy, the same coil movement, every tongue vertex compared on
// every frame. Skipped with a message when no Blender is installed ($EMALIVE_BLENDER, else
// `blender` on PATH).
#include "tests/test_support.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string findBlender() {
  if (const char* env = std::getenv("EMALIVE_BLENDER"); env && *env) return env;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::filesystem::path p = std::filesystem::path(dir) / "blender";
    if (!dir.empty() && std::filesystem::exists(p)) return p.string();
  }
  return {};
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

TEST(BlenderCrossCheck, EveryVertexWithinATenthOfAMillimetreOfBlenders) {
  const std::string blender = findBlender();
  if (blender.empty()) GTEST_SKIP() << "Blender not found (set EMALIVE_BLENDER or put blender on PATH); skipping";
  emalive::test::TempDir dir;
  const std::string out = dir.path().string();
  ASSERT_EQ(std::system((quoted(EMALIVE_EXPORT_RIG_CASE) + " " + quoted(out) + " 300").c_str()), 0);
  const std::string cmd = quoted(blender) + " -b --factory-startup --python-exit-code 3 --python " +
                          quoted(EMALIVE_CROSS_CHECK_PY) + " -- " + quoted(out) + " > " +
                          quoted(out + "/blender.log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log_file(out + "/blender.log");
  std::stringstream log;
  log << log_file.rdbuf();
  ASSERT_EQ(rc, 0) << "blender failed:\n" << log.str();
  std::ifstream in(out + "/results.json");
  ASSERT_TRUE(in) << "no results.json; blender said:\n" << log.str();
  const nlohmann::json results = nlohmann::json::parse(in);
  ASSERT_EQ(results.at("cases").size(), 2u);
  for (const auto& c : results.at("cases")) {
    SCOPED_TRACE(c.at("name").get<std::string>());
    EXPECT_EQ(c.at("frames").get<int>(), 300);
    // Blender bakes the same envelope factors (float32).
    EXPECT_LT(c.at("max_envelope_weight_error").get<double>(), 1e-5);
    EXPECT_LT(c.at("max_bone_joint_error_mm").get<double>(), 0.05);
    EXPECT_LT(c.at("max_vertex_error_mm").get<double>(), 0.1);
    EXPECT_LT(c.at("mean_vertex_error_mm").get<double>(), 0.01);
    std::printf("[ blender  ] %s: vertex error max %.5f mm, mean %.6f mm; bone joints max %.5f mm; "
                "envelope weights max |diff| %.2e\n",
                c.at("name").get<std::string>().c_str(), c.at("max_vertex_error_mm").get<double>(),
                c.at("mean_vertex_error_mm").get<double>(), c.at("max_bone_joint_error_mm").get<double>(),
                c.at("max_envelope_weight_error").get<double>());
  }
}
