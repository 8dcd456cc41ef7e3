// `emalive register --palate CONTOUR|SESSION --maxilla M.ply [--mandible J.ply] [--tongue T.obj]
// [-o RIG.json]`: places a speaker's own scans in the head frame and writes a rig file the server
// loads (docs/register.md). The maxilla's palate surface is fitted to the palate contour (robust
// point-to-plane ICP, core/register); the mandible follows the maxilla in occlusion and is opened
// about the jaw hinge to the jaw coil's bind position; the tongue takes the maxilla's transform.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "protocol/mesh/mesh_file.hpp"
#include "server/cli/cli_support.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/head_cli_support.hpp"
#include "server/cli/register_rig.hpp"
#include "server/cli/register_session.hpp"
#include "server/core/register/decimate.hpp"
#include "server/core/register/mandible_placement.hpp"
#include "server/core/register/palate_registration.hpp"
#include "server/core/sim/sensor_layout_json.hpp"
#include "server/core/solve/palate_json.hpp"
#include "protocol/math_constants.hpp"

namespace emalive::cli {

namespace {

namespace reg = core::registration;
using core::rig::TriMesh;
using Eigen::Isometry3d;
using Eigen::Vector3d;

struct RegisterArgs {
  std::string palate, maxilla, mandible, tongue, out = "rig.json", rig_template, tongue_frame = "scan";
  std::string layout, head_frame, loss = "tukey";
  std::vector<double> jaw_coil, jaw_coil_offset;
  int target_vertices = 20000;
  SessionContourOptions session;
  reg::PalateRegistrationOptions fit;
};

std::string fmt(double v, int precision = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", precision, v);
  return b;
}

TriMesh readScan(const std::string& path, const char* what, int target_vertices) {
  TriMesh mesh = core::rig::io::toTriMesh(protocol::readMeshFile(path));
  if (const std::string bad = core::rig::checkMesh(mesh, path); !bad.empty()) throw DataError(bad);
  if (mesh.triangleCount() == 0) throw DataError(path + ": the " + std::string(what) + " mesh has no triangles");
  if (target_vertices <= 0) return mesh;
  reg::DecimateOptions o;
  o.target_vertices = target_vertices;
  const reg::DecimateResult d = reg::decimateMesh(mesh, o);
  if (d.decimated)
    std::cerr << "emalive register: " << what << " " << path << ": " << d.input_vertices << " vertices ("
              << d.welded_vertices << " welded) decimated to " << d.mesh.vertexCount() << " (error "
              << fmt(d.error_mm) << " mm)\n";
  return d.mesh;
}

TriMesh transformed(const TriMesh& mesh, const Isometry3d& T) {
  TriMesh out = mesh;
  out.positions_mm = (T * mesh.positions_mm.cast<double>()).cast<float>();
  out.normals = core::rig::vertexNormals(out.positions_mm, out.triangles);
  return out;
}

bool isPalateJson(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".json";
}

std::optional<Vector3d> vec3Option(const std::vector<double>& v, const char* name) {
  if (v.empty()) return std::nullopt;
  if (v.size() != 3) throw UsageError(std::string(name) + " takes X,Y,Z (mm)");
  return Vector3d(v[0], v[1], v[2]);
}

std::string describe(const Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const Vector3d t = T.translation();
  return "rotation " + fmt(aa.angle() * kDegPerRad) + " deg about (" + fmt(aa.axis().x()) + ", " +
         fmt(aa.axis().y()) + ", " + fmt(aa.axis().z()) + "), translation (" + fmt(t.x()) + ", " + fmt(t.y()) +
         ", " + fmt(t.z()) + ") mm";
}

void run(RegisterArgs a) {
  const auto loss = reg::robustLossFromName(a.loss);
  if (!loss) throw UsageError("--loss " + a.loss + ": expected least_squares, huber, cauchy or tukey");
  a.fit.icp.loss = *loss;
  if (a.tongue_frame != "scan" && a.tongue_frame != "head")
    throw UsageError("--tongue-frame " + a.tongue_frame + ": expected scan or head");
  std::optional<Vector3d> jaw_coil = vec3Option(a.jaw_coil, "--jaw-coil");
  reg::MandiblePlacementOptions mandible_options;
  if (auto off = vec3Option(a.jaw_coil_offset, "--jaw-coil-offset")) mandible_options.coil_offset_mm = *off;

  // The palate contour, head frame.
  std::vector<Vector3d> contour;
  std::string contour_source;
  if (isPalateJson(a.palate)) {
    core::PalateFile pf;
    try {
      pf = core::palateFromJson(protocol::readWholeFile(a.palate), a.palate);
    } catch (const core::LayoutError& e) {
      throw DataError(e.what());
    }
    contour = pf.contour.points_mm;
    contour_source = a.palate + " (" + std::to_string(contour.size()) + " points)";
  } else {
    a.session.layout = a.layout;
    a.session.head_frame = a.head_frame;
    const SessionContour s = contourFromSession(a.palate, a.session);
    contour = s.contour.points_mm;
    if (!jaw_coil) jaw_coil = s.jaw_coil_mm;
    contour_source = a.palate + " (upper envelope of " + std::to_string(s.tongue_coils) + " tongue coils over " +
                     std::to_string(s.samples) + " samples: " + std::to_string(contour.size()) + " points, x " +
                     fmt(s.contour.x_min_mm) + " .. " + fmt(s.contour.x_max_mm) + " mm)";
  }
  if (static_cast<int>(contour.size()) < a.fit.min_contour_points)
    throw DataError(a.palate + ": the palate contour has " + std::to_string(contour.size()) + " points, at least " +
                    std::to_string(a.fit.min_contour_points) + " are needed to fit the maxilla");

  RigTemplate tpl = loadRigTemplate(a.rig_template);
  if (!jaw_coil)
    for (const auto& [name, p] : tpl.file.rig.bind_pose_mm)
      if (name == tpl.file.rig.jaw.sensor) jaw_coil = p;

  // Maxilla: decimate, fit.
  const TriMesh maxilla = readScan(a.maxilla, "maxilla", a.target_vertices);
  const reg::PalateRegistration r =
      reg::registerPalate(maxilla.positions_mm.cast<double>(), maxilla.triangles, contour, a.fit);
  if (!r.ok())
    throw DataError(a.maxilla + ": cannot register the maxilla to the palate contour of " + a.palate + ": " + r.message +
                    (r.warning.empty() ? "" : "; " + r.warning));
  const reg::FitStats& f = r.fit;
  std::ostringstream fit_text;
  fit_text << "palate fit: rms " << fmt(f.rms_mm) << " mm, median " << fmt(f.median_mm) << " mm, max " << fmt(f.max_mm)
           << " mm, " << f.inliers << "/" << f.points << " contour points within " << fmt(a.fit.inlier_mm) << " mm (inlier rms "
           << fmt(f.inlier_rms_mm) << " mm), loss " << a.loss << ", " << r.iterations << " iterations, " << r.starts
           << " starts; scan front at x = " << fmt(r.origin_distance_mm) << " mm; arch width front "
           << fmt(r.arch.front_mm) << " mm, back " << fmt(r.arch.back_mm) << " mm ("
           << (r.arch_reversed ? "BACK TO FRONT" : "front narrower: the right way round") << "); palate region "
           << r.region_triangles << " triangles; symmetry plane mirror rms "
           << fmt(r.symmetry.mirror_rms_mm) << " mm";
  std::cerr << "emalive register: contour " << contour_source << "\n"
            << "emalive register: " << fit_text.str() << "\n"
            << "emalive register: maxilla scan -> head: " << describe(r.T_head_mesh) << "\n";
  if (!r.warning.empty()) std::cerr << "emalive register: warning: " << r.warning << "\n";

  RegisteredRig out;
  out.rig = tpl.file.rig;
  out.maxilla = transformed(maxilla, r.T_head_mesh);
  out.tongue = tpl.tongue;
  if (!a.tongue.empty()) {
    const TriMesh t = readScan(a.tongue, "tongue", a.target_vertices);
    out.tongue = a.tongue_frame == "head" ? t : transformed(t, r.T_head_mesh);
  }
  if (!a.mandible.empty()) {
    const TriMesh m = readScan(a.mandible, "mandible", a.target_vertices);
    const core::rig::JawDescription& jaw = tpl.file.rig.jaw;
    const reg::MandiblePlacement p = reg::placeMandible(m.positions_mm.cast<double>(), r.T_head_mesh, jaw_coil,
                                                        jaw.pivot_mm, jaw.axis, mandible_options);
    out.mandible = transformed(m, p.T_head_mesh);
    std::cerr << "emalive register: mandible: in occlusion with the maxilla";
    if (jaw_coil && p.found_edge)
      std::cerr << ", opened " << fmt(p.hinge_angle_deg) << " deg about the hinge to the jaw coil at (" << fmt(jaw_coil->x())
                << ", " << fmt(jaw_coil->y()) << ", " << fmt(jaw_coil->z()) << ") mm (coil site " << fmt(p.coil_residual_mm)
                << " mm from it)";
    std::cerr << "\n";
    if (jaw_coil && !tpl.file.rig.jaw.sensor.empty()) {
      bool set = false;
      for (auto& [name, pos] : out.rig.bind_pose_mm)
        if (name == tpl.file.rig.jaw.sensor) pos = *jaw_coil, set = true;
      if (!set && !out.rig.bind_pose_mm.empty()) out.rig.bind_pose_mm.push_back({tpl.file.rig.jaw.sensor, *jaw_coil});
    }
  }
  out.comment = "Registered by emalive register from " + a.maxilla + " and the palate contour of " + a.palate + " (" +
                fit_text.str() + "); template: " + tpl.name + ". Head frame: origin at the upper incisor tip, x anterior, y left, z up.";
  const auto written = writeRegisteredRig(a.out, out);
  std::cerr << "emalive register: -> " << a.out << " (";
  for (std::size_t i = 0; i < written.size(); ++i) std::cerr << (i ? ", " : "") << written[i].filename().string();
  std::cerr << "), loaded back as a rig\n";
}

}  // namespace

void addRegisterCommand(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("register", "place a speaker's own scans in the head frame");
  sub->footer(
      "The maxilla's palate surface is fitted to the palate contour by robust point-to-plane ICP, with its\n"
      "symmetry plane on the head's midsagittal plane and its arch the right way round (narrower at the\n"
      "incisors than at the molars); the mandible follows the maxilla in occlusion and is opened about the\n"
      "rig's jaw hinge to the jaw coil; the tongue takes the maxilla's transform. Meshes\n"
      "are decimated to --target-vertices and written beside RIG.json (docs/register.md).");
  auto a = std::make_shared<RegisterArgs>();
  sub->add_option("--palate", a->palate,
                  "PALATE.json from 'emalive palate', or a session (.pos/.amp/...) whose tongue coils give the contour")
      ->required()->check(CLI::ExistingFile);
  sub->add_option("--maxilla", a->maxilla, "maxilla scan (PLY/OBJ, mm)")->required()->check(CLI::ExistingFile);
  sub->add_option("--mandible", a->mandible, "mandible scan, in the maxilla scan's frame, teeth in occlusion")
      ->check(CLI::ExistingFile);
  sub->add_option("--tongue", a->tongue, "tongue mesh (default: the template's)")->check(CLI::ExistingFile);
  sub->add_option("--tongue-frame", a->tongue_frame, "frame of --tongue: scan (the maxilla's; default) or head");
  sub->add_option("-o,--out", a->out, "RIG.json to write (default rig.json); meshes go beside it");
  sub->add_option("--template", a->rig_template, "rig file whose curve, hooks, chain, envelopes and hinge are kept "
                                                 "(default: the built-in mngu0 demo rig)")->check(CLI::ExistingFile);
  sub->add_option("--target-vertices", a->target_vertices, "decimate scans above this vertex count (default 20000; 0 = never)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--loss", a->loss, "robust loss: tukey (default), cauchy, huber, least_squares");
  sub->add_option("--band-mm", a->fit.region.band_mm, "palate region: within this distance of the symmetry plane (default 8)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-angle-deg", a->fit.region.max_angle_deg,
                  "palate region: normals within this angle of 'down' (default 60)")->check(CLI::Range(1.0, 90.0));
  sub->add_option("--inlier-mm", a->fit.inlier_mm, "contour points within this distance count as inliers (default 2)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-inliers", a->fit.min_inlier_fraction, "fail below this inlier fraction (default 0.6)")
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--max-rms-mm", a->fit.max_rms_mm, "fail when the inliers' rms distance exceeds this (default 1)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--jaw-coil", a->jaw_coil, "jaw coil bind position X,Y,Z (head frame, mm; default: from the session, "
                                            "else the template's bind pose)")->delimiter(',')->expected(3);
  sub->add_option("--jaw-coil-offset", a->jaw_coil_offset, "jaw coil minus lower incisal edge X,Y,Z (mm; default 2.2,0,-4)")
      ->delimiter(',')->expected(3);
  sub->add_option("--layout", a->layout, "session: sensor layout NAME or FILE.json (default: layout.json beside it)");
  sub->add_option("--head-frame", a->head_frame, "session: HEADFRAME.json from 'emalive biteplate'")->check(CLI::ExistingFile);
  sub->add_option("--bind-samples", a->session.bind_samples, "session: jaw coil bind = median of the first N samples (default 200)")
      ->check(CLI::PositiveNumber);
  sub->callback([a] { run(*a); });
}

}  // namespace emalive::cli
