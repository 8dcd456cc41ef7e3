#pragma once
// The rig file (JSON, docs/rig-file.md): a RigDescription plus the mesh files, which are paths
// relative to the rig file's folder. Lives beside core (target emalive_rig_io, which links core
// and protocol) because it reads files; the core rig itself does no I/O.
// Errors are protocol::FormatError: JSON syntax errors with their byte offset, content errors
// naming the key path (e.g. "hooks[1].falloff").
#include "protocol/mesh/mesh.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/rig_description.hpp"
#include "server/core/rig/tri_mesh.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace emalive::core::rig::io {

struct RigFile {
  RigDescription rig;
  std::string tongue_mesh;    // required
  std::string maxilla_mesh;   // optional ("" = none)
  std::string mandible_mesh;  // optional
};

RigFile parseRigFile(std::string_view json_text, const std::string& file_name = "<rig>");
std::string writeRigFile(const RigFile& file);

struct LoadedRig {
  RigFile file;
  TriMesh tongue, maxilla, mandible;  // maxilla/mandible empty when not given
};

// Reads the rig file and its meshes. Throws protocol::FormatError.
LoadedRig loadRigFile(const std::filesystem::path& path);
// Builds the rig of a loaded file; a RigError (e.g. an uncovered vertex) becomes a FormatError
// naming the rig file.
Rig makeRig(const LoadedRig& loaded, const std::string& file_name);

TriMesh toTriMesh(const protocol::Mesh& mesh);
protocol::Mesh toMesh(const TriMesh& mesh);
// Positions/normals of an evaluated tongue with the rest mesh's triangles, for writing.
protocol::Mesh toMesh(const Eigen::Matrix3Xf& positions, const Eigen::Matrix3Xf& normals,
                      const Eigen::Matrix3Xi& triangles);

}  // namespace emalive::core::rig::io
