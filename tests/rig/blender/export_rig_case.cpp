// Writes the Blender cross-check cases (tests/rig/blender/cross_check.py reads them):
//   export_rig_case OUT_DIR [FRAMES]
// OUT_DIR/cases.json holds, per case, everything Blender needs to build the same rig (NURBS
// control points, hooks with their centres, the rest bone chain, the spline IK settings, the
// envelopes, the tongue mesh), our raw envelope factors (every bone, before the top-4 cut), our
// baked top-4 weights, and per frame the coil positions; OUT_DIR/<case>.ours.f32 holds our
// evaluated tongue vertices (frames × vertices × xyz, float32 little-endian, mm).
//
// The rig is the default demo rig (mngu0 layout, 3 k-vertex tongue) without its jaw (Blender
// would need a rotating hook for the jaw-carried root; the jaw hinge is checked elsewhere), with
// coil movement from the speech-like simulator (SpeechMotion), exaggerated ×1.5 so that the
// chain stretches and bends well beyond normal speech. Cases: "fit_curve" and "keep_length".
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/envelope.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/sim/speech_motion.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace emalive::core;
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// Coil positions of frame i: the bind pose moved by the simulated articulators.
Eigen::Matrix3Xd coilsAt(const rig::Rig& r, const ArticulatorState& s) {
  Eigen::Matrix3Xd c = r.bindPose();
  const double k = 1.5;
  const double twist = std::sin(s.tongue_twist_deg * 3.14159265358979 / 180.0);
  const Eigen::Vector3d body(k * s.tongue_front_mm, k * 4.0 * twist, k * s.tongue_high_mm);
  const Eigen::Vector3d tip(k * s.tip_front_mm, k * 6.0 * twist, k * s.tip_up_mm);
  for (int slot = 0; slot < c.cols(); ++slot) {
    const std::string& name = r.sensorNames()[slot];
    if (name == "T1") c.col(slot) += body + tip;
    else if (name == "T2") c.col(slot) += body + 0.5 * tip;
    else if (name == "T3") c.col(slot) += body - Eigen::Vector3d(0, 0, 0.3 * k * s.tongue_front_mm);
  }
  return c;
}

json makeCase(const std::string& name, rig::RigDescription d, const rig::TriMesh& tongue, int frames,
              const std::filesystem::path& out_dir) {
  d.jaw.sensor.clear();
  d.curve.jaw_carried.clear();
  std::vector<std::pair<std::string, Eigen::Vector3d>> bind;
  for (const auto& [s, p] : d.bind_pose_mm)
    if (s != "jaw") bind.emplace_back(s, p);
  d.bind_pose_mm = bind;
  rig::Rig r(d, tongue);

  json c;
  c["name"] = name;
  json pts = json::array();
  for (std::size_t i = 0; i < d.curve.points_mm.size(); ++i) {
    const Eigen::Vector3d& p = d.curve.points_mm[i];
    pts.push_back({p.x(), p.y(), p.z(), d.curve.weights.empty() ? 1.0 : d.curve.weights[i]});
  }
  c["curve"] = {{"order", d.curve.order}, {"resolution", d.curve.resolution}, {"points", pts}};
  json hooks = json::array();
  for (const auto& h : d.hooks) {
    const Eigen::Vector3d centre = r.bindPose().col(r.sensorIndex(h.sensor));
    hooks.push_back({{"sensor", h.sensor}, {"points", h.points}, {"strength", h.strength},
                     {"falloff", std::string(rig::falloffShapeName(h.falloff))}, {"radius_mm", h.radius_mm},
                     {"centre_mm", vec(centre)}});
  }
  c["hooks"] = hooks;
  json bind_json = json::object();
  for (int s = 0; s < r.bindPose().cols(); ++s) bind_json[r.sensorNames()[s]] = vec(r.bindPose().col(s));
  c["bind_mm"] = bind_json;
  c["chain"] = {{"bones", d.chain.bone_count},
                {"stretch", std::string(rig::stretchModeName(d.chain.stretch))},
                {"xz_scale", std::string(rig::xzScaleModeName(d.chain.xz_scale))},
                {"bulge", d.chain.bulge},
                {"even_divisions", d.chain.even_divisions}};
  json bones = json::array();
  for (const rig::BonePose& b : r.chain().rest())
    bones.push_back({{"head", vec(b.head)}, {"tail", vec(b.tail)}, {"z_axis", vec(b.rotation.col(2))}});
  c["rest_bones"] = bones;
  const rig::EnvelopeDescription& e = d.envelope;
  c["envelope"] = {{"radius_head_mm", e.radius_head_mm}, {"radius_tail_mm", e.radius_tail_mm},
                   {"falloff_mm", e.falloff_mm}};

  const int n = tongue.vertexCount();
  std::vector<float> verts(tongue.positions_mm.data(), tongue.positions_mm.data() + 3 * n);
  std::vector<int> tris(tongue.triangles.data(), tongue.triangles.data() + 3 * tongue.triangleCount());
  c["mesh"] = {{"vertices", verts}, {"triangles", tris}};
  // Raw envelope factors (vertex-major, every bone) and the baked top-4 weights we skin with.
  std::vector<double> raw;
  raw.reserve(static_cast<std::size_t>(n) * r.chain().boneCount());
  for (int v = 0; v < n; ++v)
    for (const rig::BonePose& b : r.chain().rest())
      raw.push_back(rig::envelopeFactor(tongue.positions_mm.col(v).cast<double>(), b.head, b.tail, e.radius_head_mm,
                                        e.radius_tail_mm, e.falloff_mm));
  c["raw_factors"] = raw;
  std::vector<int> wb;
  std::vector<float> ww;
  for (int v = 0; v < n; ++v)
    for (int k = 0; k < rig::kMaxInfluences; ++k) {
      wb.push_back(r.weights().bones(k, v));
      ww.push_back(r.weights().weights(k, v));
    }
  c["weights"] = {{"bones", wb}, {"weights", ww}};

  SpeechMotion motion(20261213);
  rig::RigFrame f = r.makeFrame();
  json frame_list = json::array();
  std::ofstream ours(out_dir / (name + ".ours.f32"), std::ios::binary);
  json bone_heads = json::array();
  for (int i = 0; i < frames; ++i) {
    const ArticulatorState& s = motion.step(0.005);
    const Eigen::Matrix3Xd coils = i == 0 ? r.bindPose() : coilsAt(r, s);
    r.evaluate(coils, f);
    json fc = json::object();
    for (int slot = 0; slot < coils.cols(); ++slot) fc[r.sensorNames()[slot]] = vec(coils.col(slot));
    frame_list.push_back(fc);
    json heads = json::array();
    for (const rig::BonePose& b : f.bones) heads.push_back({vec(b.head), vec(b.tail)});
    bone_heads.push_back(heads);
    ours.write(reinterpret_cast<const char*>(f.tongue_pos_mm.data()), sizeof(float) * 3 * n);
  }
  c["frames"] = frame_list;
  c["our_bones"] = bone_heads;
  ours.close();
  if (!ours) throw std::runtime_error("cannot write " + (out_dir / (name + ".ours.f32")).string());
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR [FRAMES]\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out = argv[1];
    const int frames = argc > 2 ? std::atoi(argv[2]) : 300;
    std::filesystem::create_directories(out);
    const rig::assets::DemoAssets a = rig::assets::makeDemoAssets();
    json cases = json::array();
    cases.push_back(makeCase("fit_curve", a.rig, a.tongue, frames, out));
    rig::RigDescription keep = a.rig;
    keep.chain.stretch = rig::StretchMode::KeepLength;
    cases.push_back(makeCase("keep_length", keep, a.tongue, frames, out));
    std::ofstream(out / "cases.json") << json{{"units", "mm"}, {"cases", cases}}.dump();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_rig_case: %s\n", e.what());
    return 1;
  }
  return 0;
}
