// emalive_make_assets [CONFIG_DIR]: writes the procedurally generated demo anatomy and the
// default mngu0 rig: CONFIG_DIR/assets/{tongue,maxilla,mandible}.ply (binary little-endian, no
// normals — the rig computes them) and CONFIG_DIR/rigs/mngu0.json. CONFIG_DIR defaults to the
// source tree's config/. Deterministic: the same build writes the same bytes.
#include "protocol/format_error.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/rig/rig.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>

namespace fs = std::filesystem;
using namespace emalive::core::rig;

int main(int argc, char** argv) {
  if (argc > 2 || (argc == 2 && std::string(argv[1]) == "--help")) {
    std::cout << "usage: emalive_make_assets [CONFIG_DIR]   (default " << EMALIVE_CONFIG_DIR << ")\n";
    return argc > 2 ? 2 : 0;
  }
  const fs::path config = argc == 2 ? fs::path(argv[1]) : fs::path(EMALIVE_CONFIG_DIR);
  try {
    const assets::DemoAssets a = assets::makeDemoAssets();
    // Check the rig builds (every vertex enveloped, the collision fields) before writing anything.
    const RigDescription rig_description = assets::defaultRigDescription(a);
    Rig rig(rig_description, a.tongue, a.maxilla, a.mandible);
    fs::create_directories(config / "assets");
    fs::create_directories(config / "rigs");
    auto write = [&](const char* name, const TriMesh& m) {
      emalive::protocol::Mesh out = io::toMesh(m);
      out.normals.clear();
      emalive::protocol::writeMeshFile(config / "assets" / name, out);
      std::cout << (config / "assets" / name).string() << ": " << m.vertexCount()
                << " vertices, " << m.triangleCount() << " triangles\n";
    };
    write("tongue.ply", a.tongue);
    write("maxilla.ply", a.maxilla);
    write("mandible.ply", a.mandible);
    io::RigFile f{rig_description, "../assets/tongue.ply", "../assets/maxilla.ply", "../assets/mandible.ply"};
    std::ofstream(config / "rigs" / "mngu0.json") << io::writeRigFile(f);
    std::cout << (config / "rigs" / "mngu0.json").string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "emalive_make_assets: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
