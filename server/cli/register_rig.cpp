#include "server/cli/register_rig.hpp"

#include <nlohmann/json.hpp>

#include "protocol/mesh/mesh_file.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/core/rig/assets/demo_assets.hpp"

namespace emalive::cli {

namespace fs = std::filesystem;
namespace rio = core::rig::io;

RigTemplate loadRigTemplate(const std::string& path) {
  RigTemplate t;
  if (path.empty()) {
    core::rig::assets::DemoAssets a = core::rig::assets::makeDemoAssets();
    t.file.rig = a.rig;
    t.tongue = std::move(a.tongue);
    t.name = "the built-in mngu0 demo rig";
    return t;
  }
  rio::LoadedRig loaded = rio::loadRigFile(path);
  t.file = loaded.file;
  t.tongue = std::move(loaded.tongue);
  t.name = path;
  return t;
}

std::vector<fs::path> writeRegisteredRig(const fs::path& out, const RegisteredRig& r) {
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string stem = out.stem().string();
  rio::RigFile file;
  file.rig = r.rig;
  std::vector<fs::path> written;
  auto put = [&](const core::rig::TriMesh& mesh, const std::string& part) {
    const std::string name = stem + "-" + part + ".ply";
    protocol::writeMeshFile(dir / name, rio::toMesh(mesh));
    written.push_back(dir / name);
    return name;
  };
  file.tongue_mesh = put(r.tongue, "tongue");
  file.maxilla_mesh = put(r.maxilla, "maxilla");
  if (r.mandible) file.mandible_mesh = put(*r.mandible, "mandible");
  std::string json = rio::writeRigFile(file);
  if (!r.comment.empty()) {
    // RigFile has no comment field: splice it in after "units", keeping the key order.
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(json);
    nlohmann::ordered_json k;
    for (const auto& [key, value] : j.items()) {
      k[key] = value;
      if (key == "units") k["comment"] = r.comment;
    }
    if (!k.contains("comment")) k["comment"] = r.comment;
    json = k.dump(2) + "\n";
  }
  writeTextFile(out.string(), json);
  // Load it back as the server would.
  const rio::LoadedRig loaded = rio::loadRigFile(out);
  (void)rio::makeRig(loaded, out.string());
  return written;
}

}  // namespace emalive::cli
