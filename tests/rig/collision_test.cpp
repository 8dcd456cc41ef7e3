// Tongue collision: the signed distance field on analytic shapes, the collider on the demo
// anatomy (checked by an exact point-in-mesh test that does not use the field), the rig file's
// collision section.
#include "protocol/format_error.hpp"
#include "server/core/rig/assets/demo_assets.hpp"
#include "server/core/rig/io/rig_file.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/rig_error.hpp"
#include "server/core/rig/signed_distance_field.hpp"
#include "server/core/rig/tongue_collider.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <random>

using namespace emalive::core::rig;
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr double kPi = 3.14159265358979323846;

TriMesh fromLists(const std::vector<Vector3d>& v, const std::vector<Eigen::Vector3i>& t) {
  TriMesh m;
  m.positions_mm.resize(3, v.size());
  for (std::size_t i = 0; i < v.size(); ++i) m.positions_mm.col(i) = v[i].cast<float>();
  m.triangles.resize(3, t.size());
  for (std::size_t i = 0; i < t.size(); ++i) m.triangles.col(i) = t[i];
  return m;
}

// Closed UV sphere, outward (counter-clockwise seen from outside).
TriMesh sphere(const Vector3d& c, double r, int rings, int segs) {
  std::vector<Vector3d> v{c + Vector3d(0, 0, r)};
  std::vector<Eigen::Vector3i> t;
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      const double th = kPi * i / rings, ph = 2 * kPi * j / segs;
      v.push_back(c + r * Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  v.push_back(c - Vector3d(0, 0, r));
  const int south = static_cast<int>(v.size()) - 1;
  auto at = [&](int i, int j) { return 1 + (i - 1) * segs + (j % segs); };
  for (int j = 0; j < segs; ++j) t.push_back({0, at(1, j), at(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  for (int j = 0; j < segs; ++j) t.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
  return fromLists(v, t);
}

// Closed box of half-extents h, posed by T, outward.
TriMesh box(const Vector3d& h, const Eigen::Isometry3d& T) {
  std::vector<Vector3d> v;
  for (int k = 0; k < 8; ++k)
    v.push_back(T * Vector3d(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z()));
  const std::vector<Eigen::Vector3i> t = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                          {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return fromLists(v, t);
}

TriMesh merged(const TriMesh& a, const TriMesh& b) {
  TriMesh m;
  m.positions_mm.resize(3, a.vertexCount() + b.vertexCount());
  m.positions_mm << a.positions_mm, b.positions_mm;
  m.triangles.resize(3, a.triangleCount() + b.triangleCount());
  m.triangles << a.triangles, (b.triangles.array() + a.vertexCount()).matrix();
  return m;
}

// Signed distance of a posed box (exact).
double boxDistance(const Vector3d& h, const Eigen::Isometry3d& T, const Vector3d& p) {
  const Vector3d q = (T.inverse() * p).cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

// ---- exact point-in-mesh, independent of the field ------------------------------------------
// Connected components; a closed one (every edge on two faces) contains p when its generalised
// winding number (exact sum of solid angles) exceeds 1/2. The demo maxilla's one open
// component is the palate sheet, a height field with normals facing down at the tongue: the
// bone is above it, so p is inside when a ray from p straight down crosses the sheet an odd
// number of times.
struct ExactSolid {
  struct Part {
    std::vector<Eigen::Matrix3d> tris;  // columns = vertices
    Eigen::AlignedBox3d box;
    bool closed = true;
  };
  std::vector<Part> parts;

  explicit ExactSolid(const TriMesh& m) {
    const int n = m.vertexCount();
    std::vector<int> root(n);
    for (int v = 0; v < n; ++v) root[v] = v;
    std::function<int(int)> find = [&](int v) { return root[v] == v ? v : root[v] = find(root[v]); };
    for (int t = 0; t < m.triangleCount(); ++t)
      for (int e = 1; e < 3; ++e) root[find(m.triangles(e, t))] = find(m.triangles(0, t));
    std::map<int, int> part_of;
    std::map<std::pair<int, int>, int> edge_count;
    std::vector<int> tri_part(m.triangleCount());
    for (int t = 0; t < m.triangleCount(); ++t) {
      const int r = find(m.triangles(0, t));
      if (!part_of.count(r)) part_of[r] = static_cast<int>(part_of.size()), parts.emplace_back();
      Part& p = parts[part_of[r]];
      tri_part[t] = part_of[r];
      Eigen::Matrix3d tri;
      for (int e = 0; e < 3; ++e) {
        tri.col(e) = m.positions_mm.col(m.triangles(e, t)).cast<double>();
        p.box.extend(Vector3d(tri.col(e)));
        const int a = m.triangles(e, t), b = m.triangles((e + 1) % 3, t);
        ++edge_count[{std::min(a, b), std::max(a, b)}];
      }
      p.tris.push_back(tri);
    }
    for (int t = 0; t < m.triangleCount(); ++t)
      for (int e = 0; e < 3; ++e) {
        const int a = m.triangles(e, t), b = m.triangles((e + 1) % 3, t);
        if (edge_count[{std::min(a, b), std::max(a, b)}] != 2) parts[tri_part[t]].closed = false;
      }
  }
  static double solidAngle(const Eigen::Matrix3d& t, const Vector3d& p) {
    const Vector3d a = t.col(0) - p, b = t.col(1) - p, c = t.col(2) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    return 2.0 * std::atan2(a.dot(b.cross(c)),
                            la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la);
  }
  static bool downRayHits(const Eigen::Matrix3d& t, const Vector3d& p) {
    // 2-D point-in-triangle in xy, then the triangle's height at p below p.
    const Eigen::Vector2d q = p.head<2>(), a = t.col(0).head<2>(), b = t.col(1).head<2>(),
                          c = t.col(2).head<2>();
    auto cross2 = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
    const double d = cross2(b - a, c - a);
    if (std::abs(d) < 1e-12) return false;
    const double u = cross2(q - a, c - a) / d, v = cross2(b - a, q - a) / d;
    if (u < 0 || v < 0 || u + v > 1) return false;
    const double z = t(2, 0) + u * (t(2, 1) - t(2, 0)) + v * (t(2, 2) - t(2, 0));
    return z < p.z();
  }
  bool inside(const Vector3d& p) const {
    for (const Part& part : parts) {
      if (part.closed) {
        if (!part.box.contains(p)) continue;
        double w = 0;
        for (const auto& t : part.tris) w += solidAngle(t, p);
        if (w / (4 * kPi) > 0.5) return true;
      } else {
        int hits = 0;
        for (const auto& t : part.tris) hits += downRayHits(t, p);
        if (hits % 2 == 1) return true;
      }
    }
    return false;
  }
  // Exact unsigned distance (brute force over the parts whose box is near).
  double distance(const Vector3d& p, double stop_beyond) const {
    double best = std::numeric_limits<double>::infinity();
    for (const Part& part : parts) {
      if (part.box.exteriorDistance(p) > std::min(best, stop_beyond)) continue;
      for (const auto& t : part.tris) best = std::min(best, pointTriangle(t, p));
    }
    return best;
  }
  static double pointTriangle(const Eigen::Matrix3d& t, const Vector3d& p) {
    const Vector3d a = t.col(0), b = t.col(1), c = t.col(2);
    const Vector3d n = (b - a).cross(c - a);
    const Vector3d q = p - n.dot(p - a) / n.squaredNorm() * n;  // projection on the plane
    const bool in = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
                    n.dot((a - c).cross(q - c)) >= 0;
    if (in) return (p - q).norm();
    auto seg = [&](const Vector3d& u, const Vector3d& v) {
      const double s = std::clamp((p - u).dot(v - u) / (v - u).squaredNorm(), 0.0, 1.0);
      return (p - (u + s * (v - u))).norm();
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
  }
};

struct Demo {
  assets::DemoAssets a = assets::makeDemoAssets();
  ExactSolid maxilla{a.maxilla}, mandible{a.mandible};
  // Strict: every vertex is kept outside, also where the rest tongue already touches the teeth
  // (the demo tongue's sides lie within margin + falloff of the molars). RestContactIsTheRestShape
  // tests the default.
  RigDescription collisionRig(double margin = 0.5, bool keep_rest_contact = false) const {
    RigDescription d = a.rig;
    d.collision.enabled = true;
    d.collision.margin_mm = margin;
    d.collision.keep_rest_contact = keep_rest_contact;
    return d;
  }
};
Demo& demo() {
  static Demo d;
  return d;
}

// The demo tongue with its three coils raised by up_mm: the dorsum goes into the palate. At
// rest it lies within the dental arches and under the vault; kIntoPalateMm brings it 1–2 mm
// into the vault (and round the sheet's posterior rim), a contact deeper than the falloff.
constexpr double kIntoPalateMm = 10.0;
Eigen::Matrix3Xd raised(const Rig& rig, double up_mm = kIntoPalateMm) {
  Eigen::Matrix3Xd c = rig.bindPose();
  for (int s = 0; s < 3; ++s) c(2, s) += up_mm;
  return c;
}

int countInside(const ExactSolid& solid, const Eigen::Matrix3Xf& pos, const Eigen::Isometry3d& T_head_mesh) {
  int n = 0;
  const Eigen::Isometry3d inv = T_head_mesh.inverse();
  for (int v = 0; v < pos.cols(); ++v) n += solid.inside(inv * Vector3d(pos.col(v).cast<double>()));
  return n;
}

// Vertices inside the maxilla or the (posed) mandible now that were outside both at rest.
int countNewlyInside(const RigFrame& f, const TriMesh& rest = demo().a.tongue) {
  Demo& dm = demo();
  int n = 0;
  for (int v = 0; v < rest.vertexCount(); ++v) {
    const Vector3d r = rest.positions_mm.col(v).cast<double>();
    const Vector3d p = f.tongue_pos_mm.col(v).cast<double>();
    const bool in_rest = dm.maxilla.inside(r) || dm.mandible.inside(r);
    const bool in_now = dm.maxilla.inside(p) || dm.mandible.inside(f.T_head_mandible.inverse() * p);
    n += (!in_rest && in_now) ? 1 : 0;
  }
  return n;
}

}  // namespace

// ---- the field on analytic shapes ---------------------------------------------------------

TEST(SignedDistanceField, SphereDistanceAndSignToGridAccuracy) {
  const Vector3d c(1.3, -0.7, 2.1);
  const double r = 10.0;
  const int rings = 48, segs = 96;
  const TriMesh m = sphere(c, r, rings, segs);
  SdfOptions o;
  o.voxel_mm = 0.5;
  o.padding_mm = 4.0;
  const SignedDistanceField f(m, o);
  EXPECT_EQ(f.closedComponentCount(), 1);
  // The polyhedron lies between the sphere and its inscribed radius r cos(pi/rings) (sagitta);
  // trilinear interpolation of a distance of curvature 1/rho errs by ~ 3h²/(8 rho).
  const double sagitta = r * (1.0 - std::cos(kPi / rings));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-13.5, 13.5);
  int inside = 0, outside = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vector3d p = c + Vector3d(u(rng), u(rng), u(rng));
    const double rho = (p - c).norm();
    if (rho < 3.0) continue;  // the centre is the field's medial point (a kink)
    float d;
    Vector3f g;
    ASSERT_TRUE(f.sample(p.cast<float>(), d, g)) << p.transpose();
    const double tol = sagitta + 3 * 0.25 / (8 * rho) + 1e-3;
    EXPECT_NEAR(d, rho - r, tol) << p.transpose();
    if (rho < r - tol) {
      EXPECT_LT(d, 0.0f);
      ++inside;
    }
    if (rho > r + tol) {
      EXPECT_GT(d, 0.0f);
      ++outside;
    }
    // The polyhedron's face normals stray from the radius by up to ~pi/rings, and the
    // interpolated gradient turns by up to ~h/rho more where the field bends (curvature 1/rho).
    EXPECT_GT(g.cast<double>().normalized().dot((p - c) / rho), std::cos(kPi / rings + 0.5 / rho))
        << p.transpose();
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 100);
  // Outside the grid box: no answer (the collider treats that as free space).
  float d;
  Vector3f g;
  EXPECT_FALSE(f.sample((c + Vector3d(r + 6.0, 0, 0)).cast<float>(), d, g));
  EXPECT_TRUE(f.fartherThan((c + Vector3d(r + 6.0, 0, 0)).cast<float>(), 0.5f));
  EXPECT_FALSE(f.fartherThan((c + Vector3d(r + 0.2, 0, 0)).cast<float>(), 0.5f));
}

TEST(SignedDistanceField, RotatedBoxExactOnFlatRegionsAndWithinHalfDiagonalEverywhere) {
  const Vector3d h(10.0, 5.0, 3.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  T.translation() = Vector3d(2, -1, 0.5);
  const double voxel = 0.5;
  SdfOptions o;
  o.voxel_mm = voxel;
  const SignedDistanceField f(box(h, T), o);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int flat = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vector3d local(u(rng) * (h.x() + 4), u(rng) * (h.y() + 4), u(rng) * (h.z() + 4));
    const Vector3d p = T * local;
    float d;
    Vector3f g;
    if (!f.sample(p.cast<float>(), d, g)) continue;
    const double exact = boxDistance(h, T, p);
    // Trilinear interpolation of a 1-Lipschitz function errs by at most the mean distance to
    // the cell's corners, <= sqrt(3)/2 h.
    EXPECT_NEAR(d, exact, std::sqrt(3.0) / 2 * voxel) << local.transpose();
    // Where one face is the closest feature over a whole neighbourhood (3 cells), the distance
    // is linear and interpolated exactly.
    const Vector3d q = local.cwiseAbs() - h;
    int axis;
    const double top = q.maxCoeff(&axis);
    bool one_face = true;
    for (int a = 0; a < 3; ++a)
      if (a != axis) one_face = one_face && (top > 0 ? q[a] < -3 * voxel : q[a] < top - 3 * voxel);
    if (one_face && top > -std::min({h.x(), h.y(), h.z()}) + 3 * voxel) {
      ++flat;
      EXPECT_NEAR(d, exact, 2e-3) << local.transpose();
      if (std::abs(exact) > 1e-2) {
        EXPECT_EQ(d < 0, exact < 0);
      }
    }
  }
  EXPECT_GT(flat, 1000);
}

TEST(SignedDistanceField, UnionOfOverlappingShellsIsInsideAtTheBuriedFaces) {
  // A tooth (small box) half sunk into a gum (large box): points inside the gum next to the
  // tooth's buried faces are inside the union; the buried triangles are found and dropped.
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d Tt = I;
  Tt.translation() = Vector3d(0.3, 0.2, 4.1);
  const TriMesh m = merged(box({8, 8, 4}, I), box({2, 2, 3}, Tt));
  SdfOptions o;
  o.voxel_mm = 0.5;
  const SignedDistanceField f(m, o);
  EXPECT_EQ(f.componentCount(), 2);
  EXPECT_EQ(f.closedComponentCount(), 2);
  EXPECT_GE(f.buriedTriangleCount(), 2);  // at least the tooth's bottom face
  float d;
  Vector3f g;
  for (const Vector3d& p : {Vector3d(0.3, 0.2, 0.6), Vector3d(2.6, 0.2, 2.0), Vector3d(0.3, 2.7, 2.5)}) {
    ASSERT_TRUE(f.sample(p.cast<float>(), d, g));
    EXPECT_LT(d, -0.5f) << p.transpose();
  }
  ASSERT_TRUE(f.sample(Vector3f(3.0f, 0.2f, 5.5f), d, g));  // beside the tooth, above the gum
  EXPECT_NEAR(d, 0.7f, 0.05f);  // to the tooth's side wall
}

TEST(SignedDistanceField, OpenSheetIsSolidBehindItsFacesAndFreeBeyondItsRim) {
  // A 20 × 20 mm sheet in z = 0 facing +z (a palate facing the tongue would face down).
  std::vector<Vector3d> v;
  std::vector<Eigen::Vector3i> t;
  const int n = 21;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) v.push_back({-10.0 + i, -10.0 + j, 0.0});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      t.push_back({a, a + 1, a + n + 1});
      t.push_back({a, a + n + 1, a + n});
    }
  SdfOptions o;
  o.voxel_mm = 0.5;
  const SignedDistanceField f(fromLists(v, t), o);
  EXPECT_EQ(f.closedComponentCount(), 0);
  float d;
  Vector3f g;
  ASSERT_TRUE(f.sample(Vector3f(1.2f, -3.4f, 2.0f), d, g));
  EXPECT_NEAR(d, 2.0f, 1e-3f);
  EXPECT_NEAR(g.z(), 1.0f, 1e-3f);
  ASSERT_TRUE(f.sample(Vector3f(1.2f, -3.4f, -1.5f), d, g));
  EXPECT_NEAR(d, -1.5f, 1e-3f);
  EXPECT_NEAR(g.z(), 1.0f, 1e-3f);  // out of the sheet's back = up through it
  ASSERT_TRUE(f.sample(Vector3f(12.5f, 0.3f, -1.0f), d, g));  // beyond the rim, below
  EXPECT_GT(d, 2.0f);
}

TEST(SignedDistanceField, RejectsBadSetUp) {
  SdfOptions o;
  o.voxel_mm = 0.0;
  EXPECT_THROW(SignedDistanceField(sphere({0, 0, 0}, 5, 8, 16), o), RigError);
  o.voxel_mm = 0.01;
  o.max_nodes = 1000;
  EXPECT_THROW(SignedDistanceField(sphere({0, 0, 0}, 5, 8, 16), o), RigError);
  EXPECT_THROW(SignedDistanceField(TriMesh{}, SdfOptions{}), RigError);
}

// ---- the collider on the demo anatomy -----------------------------------------------------

TEST(DemoAnatomy, RestTongueIsClearOfTheTeeth) {
  // The rest demo tongue lies within the dental arches: no vertex inside the maxilla (upper
  // teeth, ridge, palate) or the mandible (lower teeth, body). Its sides may touch the lingual
  // faces of the molars (keep_rest_contact covers that), but must not sink into them: a vertex
  // deep in a molar is pushed out of its far side by any distance-field collision.
  Demo& dm = demo();
  const TriMesh& t = dm.a.tongue;
  int in_maxilla = 0, in_mandible = 0;
  double deepest = 0.0, nearest = 1e9;
  for (int v = 0; v < t.vertexCount(); ++v) {
    const Vector3d p = t.positions_mm.col(v).cast<double>();
    for (const ExactSolid* s : {&dm.maxilla, &dm.mandible}) {
      const double d = s->distance(p, 10.0);
      if (s->inside(p)) {
        ++(s == &dm.maxilla ? in_maxilla : in_mandible);
        deepest = std::max(deepest, d);
      } else {
        nearest = std::min(nearest, d);
      }
    }
  }
  std::printf("rest tongue: %d vertices inside the maxilla, %d inside the mandible, deepest %.2f mm, "
              "nearest outside %.2f mm\n", in_maxilla, in_mandible, deepest, nearest);
  EXPECT_EQ(in_maxilla, 0);
  EXPECT_EQ(in_mandible, 0);
}

TEST(TongueCollision, TonguePushedIntoThePalateEndsOutsideEveryRigidMesh) {
  Demo& dm = demo();
  Rig free_rig(dm.a.rig, dm.a.tongue);
  Rig rig(dm.collisionRig(), dm.a.tongue, dm.a.maxilla, dm.a.mandible);
  ASSERT_NE(rig.collider(), nullptr);
  RigFrame before = free_rig.makeFrame(), after = rig.makeFrame();
  const Eigen::Matrix3Xd c = raised(rig);
  free_rig.evaluate(c, before);
  rig.evaluate(c, after);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  // Without collision the raised tongue really is in the palate (else this proves nothing).
  const int into_palate = countInside(dm.maxilla, before.tongue_pos_mm, I);
  EXPECT_GT(into_palate, 50);
  EXPECT_GT(after.collision_pushed_vertices, into_palate);
  EXPECT_GE(after.collision_moved_vertices, after.collision_pushed_vertices);
  EXPECT_GT(after.collision_max_penetration_mm, 1.0f);
  EXPECT_EQ(countInside(dm.maxilla, after.tongue_pos_mm, I), 0);
  EXPECT_EQ(countInside(dm.mandible, after.tongue_pos_mm, after.T_head_mandible), 0);
  EXPECT_TRUE(after.tongue_normals.allFinite());
  EXPECT_LT((after.tongue_normals.colwise().norm().array() - 1.0f).abs().maxCoeff(), 1e-4f);
}

TEST(TongueCollision, RestContactIsTheRestShape) {
  // Default keep_rest_contact: at the bind pose the tongue is the rest mesh, although it touches
  // the teeth there; raised into the palate it is still pushed out, and no vertex that was
  // outside every rigid mesh at rest ends inside one. Both kinds of rest contact: the demo
  // tongue, whose sides lie within margin + falloff of the molars, and the same tongue 20 %
  // wider, sunk into them (as a registered scan may be).
  Demo& dm = demo();
  TriMesh wide = dm.a.tongue;
  wide.positions_mm.row(1) *= 1.2f;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  for (const TriMesh* tongue : {&dm.a.tongue, &wide}) {
    const bool sunk = tongue == &wide;
    SCOPED_TRACE(sunk ? "tongue sunk into the molars" : "demo tongue");
    Rig free_rig(dm.a.rig, *tongue);
    Rig strict(dm.collisionRig(0.5, false), *tongue, dm.a.maxilla, dm.a.mandible);
    Rig rig(dm.collisionRig(0.5, true), *tongue, dm.a.maxilla, dm.a.mandible);
    RigFrame f0 = free_rig.makeFrame(), fs = strict.makeFrame(), fr = rig.makeFrame();
    const Eigen::Matrix3Xd rest = rig.bindPose();
    free_rig.evaluate(rest, f0);
    strict.evaluate(rest, fs);
    rig.evaluate(rest, fr);
    const int inside = countInside(dm.mandible, f0.tongue_pos_mm, I) + countInside(dm.maxilla, f0.tongue_pos_mm, I);
    if (sunk)
      EXPECT_GT(inside, 20) << "the widened tongue should be in the molars at rest";
    else
      EXPECT_EQ(inside, 0);
    // Strict mode reshapes the rest tongue (else this test proves nothing).
    EXPECT_GT(fs.collision_pushed_vertices, sunk ? 100 : 20);
    EXPECT_LT((fr.tongue_pos_mm - f0.tongue_pos_mm).cwiseAbs().maxCoeff(), 1e-3f);
    EXPECT_LT(fr.collision_max_penetration_mm, 1e-4f);

    const Eigen::Matrix3Xd c = raised(rig);
    free_rig.evaluate(c, f0);
    rig.evaluate(c, fr);
    EXPECT_GT(countInside(dm.maxilla, f0.tongue_pos_mm, I), 50);
    EXPECT_GT(fr.collision_pushed_vertices, 50);
    EXPECT_EQ(countNewlyInside(fr, *tongue), 0);
  }
}

TEST(TongueCollision, VerticesFarFromTheRigidMeshesAreUnchangedBitForBit) {
  Demo& dm = demo();
  const RigDescription d = dm.collisionRig();
  Rig free_rig(dm.a.rig, dm.a.tongue);
  Rig rig(d, dm.a.tongue, dm.a.maxilla, dm.a.mandible);
  RigFrame before = free_rig.makeFrame(), after = rig.makeFrame();
  const Eigen::Matrix3Xd c = raised(rig);
  free_rig.evaluate(c, before);
  rig.evaluate(c, after);
  // A vertex can move only if it is within margin + falloff of a mesh (+ the field's error), or
  // within `rings` edges of such a vertex; its normal also if it is one edge further.
  const double reach = d.collision.margin_mm + d.collision.falloff_mm + 0.5;
  const int n = static_cast<int>(before.tongue_pos_mm.cols());
  std::vector<int> hops(n, 1 << 20);
  for (int v = 0; v < n; ++v) {
    const Vector3d p = before.tongue_pos_mm.col(v).cast<double>();
    if (dm.maxilla.distance(p, reach) <= reach || dm.maxilla.inside(p) ||
        dm.mandible.distance(before.T_head_mandible.inverse() * p, reach) <= reach ||
        dm.mandible.inside(before.T_head_mandible.inverse() * p))
      hops[v] = 0;
  }
  const Eigen::Matrix3Xi& tri = dm.a.tongue.triangles;
  for (int r = 0; r <= d.collision.rings; ++r)
    for (int t = 0; t < tri.cols(); ++t)
      for (int e = 0; e < 3; ++e) {
        const int a = tri(e, t), b = tri((e + 1) % 3, t);
        hops[a] = std::min(hops[a], hops[b] + 1);
        hops[b] = std::min(hops[b], hops[a] + 1);
      }
  int far = 0;
  for (int v = 0; v < n; ++v) {
    if (hops[v] <= d.collision.rings + 1) continue;
    ++far;
    ASSERT_EQ(after.tongue_pos_mm.col(v), before.tongue_pos_mm.col(v)) << "vertex " << v;
    ASSERT_EQ(after.tongue_normals.col(v), before.tongue_normals.col(v)) << "vertex " << v;
  }
  std::printf("%d of %d vertices far from contact\n", far, n);
  EXPECT_GT(far, before.tongue_pos_mm.cols() / 3);
}

TEST(TongueCollision, NormalsFollowTheFaceNormalChangeFormula) {
  // Step 4 evaluates each face of the contact region once; the result must be the documented
  // formula n' = normalise(n_skin + n̂_after − n̂_before) with n̂ the normalised sum of the
  // vertex's face cross products, evaluated here per vertex from the skinned and corrected
  // positions on a contact frame. Vertices with no moved corner on any of their faces keep the
  // skinned normal bit for bit.
  Demo& dm = demo();
  Rig free_rig(dm.a.rig, dm.a.tongue);
  Rig rig(dm.collisionRig(), dm.a.tongue, dm.a.maxilla, dm.a.mandible);
  ASSERT_NE(rig.collider(), nullptr);
  TongueCollider col = *rig.collider();
  RigFrame f = free_rig.makeFrame();
  free_rig.evaluate(raised(rig), f);
  Eigen::Matrix3Xf pos = f.tongue_pos_mm, nrm = f.tongue_normals;
  const CollisionStats s = col.apply(f.T_head_mandible, pos, nrm);
  ASSERT_GT(s.moved_vertices, 200);

  const Eigen::Matrix3Xi& tri = dm.a.tongue.triangles;
  const int n = static_cast<int>(pos.cols());
  std::vector<Vector3f> before(n, Vector3f::Zero()), after(n, Vector3f::Zero());
  std::vector<char> touched(n, 0);  // a face of the vertex has a moved corner
  for (int t = 0; t < tri.cols(); ++t) {
    const Vector3f b = (f.tongue_pos_mm.col(tri(1, t)) - f.tongue_pos_mm.col(tri(0, t)))
                           .cross(f.tongue_pos_mm.col(tri(2, t)) - f.tongue_pos_mm.col(tri(0, t)));
    const Vector3f a = (pos.col(tri(1, t)) - pos.col(tri(0, t))).cross(pos.col(tri(2, t)) - pos.col(tri(0, t)));
    bool moved = false;
    for (int e = 0; e < 3; ++e) moved = moved || pos.col(tri(e, t)) != f.tongue_pos_mm.col(tri(e, t));
    for (int e = 0; e < 3; ++e) {
      before[tri(e, t)] += b;
      after[tri(e, t)] += a;
      if (moved) touched[tri(e, t)] = 1;
    }
  }
  int changed = 0, checked = 0;
  for (int v = 0; v < n; ++v) {
    if (!touched[v]) {
      ASSERT_EQ(nrm.col(v), f.tongue_normals.col(v)) << "vertex " << v;
      continue;
    }
    ++checked;
    const Vector3f ref =
        (f.tongue_normals.col(v) + after[v].normalized() - before[v].normalized()).normalized();
    // The collider's "before" is the corrected position minus the displacement: float rounding.
    EXPECT_LT((nrm.col(v) - ref).norm(), 1e-5f) << "vertex " << v;
    changed += (nrm.col(v) - f.tongue_normals.col(v)).norm() > 1e-3f;
  }
  std::printf("%d normals checked against the formula, %d changed by > 1e-3\n", checked, changed);
  EXPECT_GT(changed, 100);  // else the frame does not exercise the correction
}

TEST(TongueCollision, SmoothFalloffKeepsNeighboursTogether) {
  // The correction differs between two neighbours by much less than it moves them: the worst
  // relative displacement of an edge's ends, over the largest displacement of either end, is
  // compared between the hard projection (no falloff, no propagation) and our default, over the
  // whole tongue against both jaws. The raised tongue meets the vault and the palate sheet's
  // posterior rim, where neighbours on either side of the rim are pushed in directions up to
  // 90° apart (down, and back off the rim).
  Demo& dm = demo();
  Rig free_rig(dm.a.rig, dm.a.tongue);
  const RigDescription soft = dm.collisionRig();
  RigDescription hard = soft;
  hard.collision.falloff_mm = 0.0;
  hard.collision.rings = 0;
  Rig soft_rig(soft, dm.a.tongue, dm.a.maxilla, dm.a.mandible);
  Rig hard_rig(hard, dm.a.tongue, dm.a.maxilla, dm.a.mandible);
  RigFrame before = free_rig.makeFrame(), softf = soft_rig.makeFrame(), hardf = hard_rig.makeFrame();
  const Eigen::Matrix3Xd c = raised(soft_rig);
  free_rig.evaluate(c, before);
  soft_rig.evaluate(c, softf);
  hard_rig.evaluate(c, hardf);
  auto worstJump = [&](const RigFrame& f, float& max_move) {
    const Eigen::Matrix3Xf delta = f.tongue_pos_mm - before.tongue_pos_mm;
    max_move = delta.colwise().norm().maxCoeff();
    float worst = 0;
    const Eigen::Matrix3Xi& tri = dm.a.tongue.triangles;
    for (int t = 0; t < tri.cols(); ++t)
      for (int e = 0; e < 3; ++e)
        worst = std::max(worst, (delta.col(tri(e, t)) - delta.col(tri((e + 1) % 3, t))).norm());
    return worst;
  };
  float soft_move, hard_move;
  const float soft_jump = worstJump(softf, soft_move), hard_jump = worstJump(hardf, hard_move);
  std::printf("neighbour jump: soft %.3f mm (max push %.3f), hard %.3f mm (max push %.3f)\n",
              soft_jump, soft_move, hard_jump, hard_move);
  EXPECT_GT(hard_move, 1.0f);
  // The smooth clamp and the propagation lower the worst step between neighbours below the hard
  // projection's, and below 0.6 × the largest push (decay 1/2 per ring at the rim of the moved
  // region; inside the contact patch the push is 1-Lipschitz in the penetration depth, which
  // differs between neighbours by at most an edge's rise; a contact vertex next to a deeper one
  // follows it, as far as its own contact allows).
  EXPECT_LT(soft_jump, hard_jump);
  EXPECT_LT(soft_jump, 0.6f * soft_move);
}

TEST(TongueCollision, MandibleCollidesInItsMovedPosition) {
  Demo& dm = demo();
  SdfOptions o;
  o.padding_mm = 3.0;
  SignedDistanceField jaw_field(dm.a.mandible, o);
  // The jaw opened by 12 degrees about the demo hinge.
  const JawHinge hinge{dm.a.rig.jaw.pivot_mm, dm.a.rig.jaw.axis};
  const Eigen::Isometry3d T = hinge.transform(12.0 * kPi / 180.0);
  // A small ball sunk into one part of the mandible (a tooth, or the body), 3 mm clear of every
  // other part: where overlapping shells meet, the field decides exposed vs buried surface at
  // node resolution (signed_distance_field.hpp), which is not what this test is about. Its
  // moved position must be well clear of the rest mandible.
  const TriMesh ball = sphere(Vector3d::Zero(), 1.5, 8, 16);
  Vector3d centre_rest(0, 0, 0);
  bool found = false;
  const Eigen::AlignedBox3f bb(dm.a.mandible.positions_mm.rowwise().minCoeff(),
                               dm.a.mandible.positions_mm.rowwise().maxCoeff());
  for (double x = bb.max().x(); x > bb.min().x() && !found; x -= 1.5)
    for (double z = bb.max().z(); z > bb.min().z() && !found; z -= 1.5)
      for (double y = 0.0; y <= bb.max().y() && !found; y += 1.5) {
        const Vector3d c(x, y, z);
        int in = 0;
        double clear = 1e9, depth = 0;
        for (std::size_t k = 0; k < dm.mandible.parts.size(); ++k) {
          ExactSolid::Part const& part = dm.mandible.parts[k];
          double w = 0, dist = 1e9;
          if (part.box.contains(c))
            for (const auto& t : part.tris) w += ExactSolid::solidAngle(t, c);
          if (part.box.exteriorDistance(c) < 4.0)
            for (const auto& t : part.tris) dist = std::min(dist, ExactSolid::pointTriangle(t, c));
          if (w / (4 * kPi) > 0.5) ++in, depth = dist;
          else clear = std::min(clear, dist);
        }
        if (in != 1 || depth < 1.0 || clear < 3.0) continue;
        if (dm.mandible.inside(T * c) || dm.mandible.distance(T * c, 4.0) < 3.5) continue;
        centre_rest = c, found = true;
      }
  ASSERT_TRUE(found);
  const Vector3d centre_moved = T * centre_rest;
  auto placed = [&](const Vector3d& at) {
    Eigen::Matrix3Xf p = ball.positions_mm;
    p.colwise() += at.cast<float>();
    return p;
  };
  TongueCollider col(ball, SignedDistanceField(), jaw_field, CollisionSettings{});
  Eigen::Matrix3Xf normals = vertexNormals(ball.positions_mm, ball.triangles);
  // In the moved jaw's molar: pushed out of it.
  Eigen::Matrix3Xf p = placed(centre_moved);
  EXPECT_GT(countInside(dm.mandible, p, T), 0);
  CollisionStats s = col.apply(T, p, normals);
  EXPECT_GT(s.pushed_vertices, 0);
  EXPECT_EQ(countInside(dm.mandible, p, T), 0);
  // The same ball where the molar is at rest but the jaw is open: nothing to do.
  p = placed(centre_rest);
  normals = vertexNormals(ball.positions_mm, ball.triangles);
  const Eigen::Matrix3Xf untouched = p;
  s = col.apply(T, p, normals);
  EXPECT_EQ(s.pushed_vertices, 0);
  EXPECT_EQ(p, untouched);
}

TEST(TongueCollision, RigWithoutCollisionReportsNothingAndMissingMeshIsAnError) {
  Demo& dm = demo();
  Rig rig(dm.a.rig, dm.a.tongue);
  EXPECT_EQ(rig.collider(), nullptr);
  RigFrame f = rig.makeFrame();
  rig.evaluate(raised(rig), f);
  EXPECT_EQ(f.collision_pushed_vertices, 0);
  EXPECT_EQ(f.collision_max_penetration_mm, 0.0f);
  EXPECT_THROW(Rig(dm.collisionRig(), dm.a.tongue), RigError);
  RigDescription only_maxilla = dm.collisionRig();
  only_maxilla.collision.mandible = false;
  EXPECT_NO_THROW(Rig(only_maxilla, dm.a.tongue, dm.a.maxilla, TriMesh{}));
}

// ---- the rig file's collision section -----------------------------------------------------

namespace {
std::string rigJson(const std::string& collision, bool with_maxilla = true) {
  io::RigFile f{demo().a.rig, "t.ply", with_maxilla ? "m.ply" : "", "j.ply"};
  std::string s = io::writeRigFile(f);
  if (!collision.empty()) s.insert(s.rfind('}'), ", \"collision\": " + collision + "\n");
  return s;
}
std::string errorOf(const std::string& json) {
  try {
    io::parseRigFile(json, "r.json");
  } catch (const emalive::protocol::FormatError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(RigFileCollision, ParsesWritesAndDefaults) {
  io::RigFile f = io::parseRigFile(
      rigJson(R"({"margin_mm": 0.8, "falloff_mm": 2, "rings": 3, "ring_decay": 0.25, "voxel_mm": 0.75,
                  "reach_mm": 15, "meshes": ["maxilla"]})"),
      "r.json");
  const CollisionDescription& c = f.rig.collision;
  EXPECT_TRUE(c.enabled);
  EXPECT_TRUE(c.maxilla);
  EXPECT_FALSE(c.mandible);
  EXPECT_DOUBLE_EQ(c.margin_mm, 0.8);
  EXPECT_DOUBLE_EQ(c.falloff_mm, 2.0);
  EXPECT_EQ(c.rings, 3);
  EXPECT_DOUBLE_EQ(c.ring_decay, 0.25);
  EXPECT_DOUBLE_EQ(c.voxel_mm, 0.75);
  EXPECT_DOUBLE_EQ(c.reach_mm, 15.0);
  const io::RigFile again = io::parseRigFile(io::writeRigFile(f), "again.json");
  EXPECT_TRUE(again.rig.collision.enabled);
  EXPECT_FALSE(again.rig.collision.mandible);
  EXPECT_DOUBLE_EQ(again.rig.collision.ring_decay, 0.25);
  // Without "meshes": every rigid mesh the file names.
  const io::RigFile all = io::parseRigFile(rigJson("{}"), "r.json");
  EXPECT_TRUE(all.rig.collision.maxilla && all.rig.collision.mandible);
  EXPECT_FALSE(io::parseRigFile(rigJson(R"({"enabled": false})"), "r.json").rig.collision.enabled);
  EXPECT_FALSE(io::parseRigFile(rigJson(""), "r.json").rig.collision.enabled);
}

TEST(RigFileCollision, ErrorsNameTheKeyPath) {
  EXPECT_NE(errorOf(rigJson(R"({"margin": 1})")).find("collision.margin"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"margin_mm": "1"})")).find("collision.margin_mm: a number"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"margin_mm": -1})")).find("collision.margin_mm: must be >= 0"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"rings": 40})")).find("collision.rings"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"ring_decay": 1})")).find("collision.ring_decay"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"voxel_mm": 0})")).find("collision.voxel_mm"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"meshes": ["teeth"]})")).find("collision.meshes[0]"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"meshes": []})")).find("collision.meshes"), std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"meshes": ["maxilla"]})", false)).find("collision.meshes[0]: a mesh named in meshes.maxilla"),
            std::string::npos);
  EXPECT_NE(errorOf(rigJson(R"({"enabled": 1})")).find("collision.enabled: true or false"), std::string::npos);
  EXPECT_NE(errorOf(rigJson("[]")).find("collision: an object"), std::string::npos);
}

TEST(RigFileCollision, DefaultMngu0RigCollides) {
  const auto path = std::filesystem::path(EMALIVE_SOURCE_DIR) / "config/rigs/mngu0.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " missing";
  const io::LoadedRig loaded = io::loadRigFile(path);
  EXPECT_TRUE(loaded.file.rig.collision.enabled);
  Rig rig = io::makeRig(loaded, path.string());
  ASSERT_NE(rig.collider(), nullptr);
  RigFrame f = rig.makeFrame();
  rig.evaluate(raised(rig), f);
  EXPECT_GT(f.collision_pushed_vertices, 0);
  // keep_rest_contact (the default): what touched the teeth at rest may stay, nothing new gets in.
  EXPECT_TRUE(loaded.file.rig.collision.keep_rest_contact);
  EXPECT_EQ(countNewlyInside(f), 0);
}
