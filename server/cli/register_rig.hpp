#pragma once
// Output side of `emalive register`: the template rig (a --template rig file, else the built-in
// mngu0 demo rig that config/rigs/mngu0.json is written from), and the registered rig written as
// RIG.json with its meshes beside it, then loaded back exactly as the server loads a rig file
// (core::rig::io::loadRigFile + makeRig) so that a rig that would not load is an error here.
#include <filesystem>
#include <optional>
#include <string>

#include "server/core/rig/io/rig_file.hpp"

namespace emalive::cli {

struct RigTemplate {
  core::rig::io::RigFile file;  // mesh paths are replaced on output
  core::rig::TriMesh tongue;
  std::string name;             // for messages
};

// --template FILE, or "" for the built-in demo rig.
RigTemplate loadRigTemplate(const std::string& path);

struct RegisteredRig {
  core::rig::RigDescription rig;
  core::rig::TriMesh tongue, maxilla;
  std::optional<core::rig::TriMesh> mandible;
  std::string comment;
};

// Writes `out` and <stem>-tongue.ply, <stem>-maxilla.ply [, <stem>-mandible.ply] beside it;
// returns the mesh paths written. Throws DataError / FormatError.
std::vector<std::filesystem::path> writeRegisteredRig(const std::filesystem::path& out, const RegisteredRig& rig);

}  // namespace emalive::cli
