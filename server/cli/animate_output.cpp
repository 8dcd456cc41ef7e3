#include "server/cli/animate_output.hpp"

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>

#include "protocol/anim/glb_writer.hpp"
#include "protocol/mesh/mesh_file.hpp"
#include "server/cli/progress_bar.hpp"
#include "server/core/rig/io/rig_file.hpp"

namespace emalive::cli {

namespace {

namespace rig = core::rig;
constexpr double kMetresPerMm = 1e-3;

// Head frame (x anterior, y left, z up) -> glTF (x left, y up, z front).
std::array<float, 3> toGltf(double x, double y, double z, double scale) {
  return {static_cast<float>(y * scale), static_cast<float>(z * scale), static_cast<float>(x * scale)};
}

Eigen::Matrix3d headToGltf() {
  Eigen::Matrix3d p;
  p << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  return p;
}

// m: 3 × N, float (rig output) or double (the morph basis, scaled before rounding to float).
template <typename Matrix>
void toGltfVectors(const Matrix& m, double scale, std::vector<std::array<float, 3>>& out) {
  out.resize(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.cols(); ++i) out[static_cast<std::size_t>(i)] = toGltf(m(0, i), m(1, i), m(2, i), scale);
}

protocol::GlbMesh glbMesh(const std::string& name, const rig::TriMesh& m) {
  protocol::GlbMesh g;
  g.name = name;
  toGltfVectors(m.positions_mm, kMetresPerMm, g.positions);
  toGltfVectors(m.normals.cols() == m.positions_mm.cols() ? m.normals : rig::vertexNormals(m.positions_mm, m.triangles),
                1.0, g.normals);
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t)
    g.triangles.push_back({static_cast<std::uint32_t>(m.triangles(0, t)), static_cast<std::uint32_t>(m.triangles(1, t)),
                           static_cast<std::uint32_t>(m.triangles(2, t))});
  return g;
}

protocol::GlbPose glbPose(const Eigen::Isometry3d& T_head_mandible) {
  const Eigen::Matrix3d p = headToGltf();
  const Eigen::Quaterniond q(p * T_head_mandible.linear() * p.transpose());
  const Eigen::Vector3d t = p * T_head_mandible.translation() * kMetresPerMm;
  protocol::GlbPose pose;
  pose.translation = {static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z())};
  const Eigen::Quaterniond n = q.normalized();
  pose.rotation = {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z()), static_cast<float>(n.w())};
  return pose;
}

}  // namespace

GlbOutputSummary writeAnimationGlb(AnimateRig& r, const std::string& path, const core::anim::MorphBasisOptions& options,
                                   ProgressBar* bar) {
  const std::size_t n = r.frameCount();
  protocol::GlbAnimation anim;
  anim.generator = std::string("emalive ") + EMALIVE_VERSION;
  for (std::size_t f = 0; f < n; ++f) anim.times_s.push_back(r.frameTime(f));
  const rig::TriMesh& bind = r.tongueAtBind();
  anim.morph_base = glbMesh("tongue", bind);
  const Eigen::Matrix3Xd bind_pos = bind.positions_mm.cast<double>();
  const Eigen::Matrix3Xd bind_nrm =
      (bind.normals.cols() == bind.positions_mm.cols() ? bind.normals : rig::vertexNormals(bind.positions_mm, bind.triangles))
          .cast<double>();
  const bool jaw = r.mandible().vertexCount() > 0;
  std::vector<protocol::GlbPose> jaw_poses;

  // The basis streams the frames (3 rig evaluations each, more with power iterations); the
  // mandible poses are taken on the first pass.
  std::uint64_t calls = 0;
  const core::anim::MorphBasis basis = core::anim::fitMorphBasis(
      n, static_cast<std::size_t>(bind.vertexCount()),
      [&](std::size_t f, Eigen::Matrix3Xd& dp, Eigen::Matrix3Xd& dn) {
        const rig::RigFrame& frame = r.evaluate(f);
        dp = frame.tongue_pos_mm.cast<double>() - bind_pos;
        dn = frame.tongue_normals.cast<double>() - bind_nrm;
        if (jaw && jaw_poses.size() == f) jaw_poses.push_back(glbPose(frame.T_head_mandible));
        if (bar) bar->update(++calls);
      },
      options);

  // Targets in glTF axes: positions in metres, normals unitless. Target 0 is the mean offset.
  auto target = [](std::string name, const Eigen::Matrix3Xd& p, const Eigen::Matrix3Xd& q) {
    protocol::GlbMorphTarget t;
    t.name = std::move(name);
    toGltfVectors(p, kMetresPerMm, t.positions);
    toGltfVectors(q, 1.0, t.normals);
    return t;
  };
  anim.morph_targets.push_back(target("mean", basis.mean_positions, basis.mean_normals));
  const int K = basis.components();
  for (int k = 0; k < K; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "pc_%03d", k);
    anim.morph_targets.push_back(target(name, basis.positions[static_cast<std::size_t>(k)],
                                        basis.normals[static_cast<std::size_t>(k)]));
  }
  anim.morph_weights.reserve(n * static_cast<std::size_t>(K + 1));
  for (std::size_t f = 0; f < n; ++f) {
    anim.morph_weights.push_back(1.0f);
    for (int k = 0; k < K; ++k) anim.morph_weights.push_back(static_cast<float>(basis.weights(Eigen::Index(f), k)));
  }
  anim.morph_extras = {{"components", K}, {"max_error_mm", basis.max_error}, {"error_bound_mm", options.max_error}};

  if (r.maxilla().vertexCount() > 0) anim.rigid.push_back({glbMesh("maxilla", r.maxilla()), {}});
  if (jaw) anim.rigid.push_back({glbMesh("mandible", r.mandible()), std::move(jaw_poses)});
  GlbOutputSummary s;
  s.bytes = protocol::writeAnimatedGlb(path, anim);
  s.components = K;
  s.max_error_mm = basis.max_error;
  s.meets_bound = basis.meets_bound;
  s.passes = basis.passes;
  return s;
}

std::uint64_t writeAnimationSequence(AnimateRig& r, const std::string& dir, protocol::SequenceFormat format,
                                     ProgressBar* bar) {
  const std::vector<std::string> columns = {"jaw_angle_deg", "m00", "m01", "m02", "m03_mm", "m10", "m11",
                                            "m12", "m13_mm", "m20", "m21", "m22", "m23_mm"};
  protocol::MeshSequenceWriter writer(dir, format, "tongue", r.frameCount(), columns);
  const char* ext = format == protocol::SequenceFormat::Ply ? ".ply" : ".obj";
  std::uint64_t bytes = 0;
  auto writeRest = [&](const char* name, const rig::TriMesh& m) {
    if (m.vertexCount() == 0) return;
    const std::filesystem::path p = std::filesystem::path(dir) / (std::string(name) + ext);
    const rig::TriMesh withNormals{m.positions_mm,
                                   m.normals.cols() == m.positions_mm.cols() ? m.normals
                                                                            : rig::vertexNormals(m.positions_mm, m.triangles),
                                   m.triangles};
    protocol::writeMeshFile(p, rig::io::toMesh(withNormals));
    bytes += std::filesystem::file_size(p);
  };
  writeRest("maxilla", r.maxilla());
  writeRest("mandible", r.mandible());
  const Eigen::Matrix3Xi& triangles = r.tongueRest().triangles;
  std::vector<double> extra(columns.size());
  for (std::size_t f = 0; f < r.frameCount(); ++f) {
    const rig::RigFrame& frame = r.evaluate(f);
    const Eigen::Matrix4d T = frame.T_head_mandible.matrix();
    extra[0] = frame.jaw_angle_rad * 180.0 / 3.14159265358979323846;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) extra[static_cast<std::size_t>(1 + 4 * i + j)] = T(i, j);
    writer.write(rig::io::toMesh(frame.tongue_pos_mm, frame.tongue_normals, triangles), r.frameSample(f),
                 r.frameTime(f), extra);
    if (bar) bar->update(f + 1);
  }
  writer.close();
  return bytes + writer.bytesWritten() + std::filesystem::file_size(std::filesystem::path(dir) / "frames.csv");
}

}  // namespace emalive::cli
