#include "server/core/rig/assets/demo_assets.hpp"

#include "server/core/rig/arc_length_polyline.hpp"
#include "server/core/rig/assets/mesh_builder.hpp"
#include "server/core/rig/nurbs_curve.hpp"
#include "protocol/math_constants.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace emalive::core::rig::assets {

namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;
using Ring = std::vector<Vector3f>;

constexpr double kDorsumOffsetMm = 5.0;  // the rig curve runs this far under the dorsum
constexpr double kTipCapMm = 6.0;        // the rounded tip reaches this far past the curve end

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}
double signedPow(double v, double e) { return std::copysign(std::pow(std::abs(v), e), v); }

// ---- the bind curve -------------------------------------------------------------------------

struct CurveFrame {
  Vector3d p, t, up, lateral;
};

class BindCurve {
 public:
  explicit BindCurve(const RigDescription& rig) {
    const int n = static_cast<int>(rig.curve.points_mm.size());
    Eigen::Matrix3Xd p(3, n);
    for (int i = 0; i < n; ++i) p.col(i) = rig.curve.points_mm[i];
    curve_ = NurbsCurve(rig.curve.order, p, Eigen::VectorXd::Ones(n));
    poly_.reserve(n, 64);
    poly_.rebuild(curve_);
  }
  double length() const { return poly_.length(); }
  CurveFrame at(double s) const {
    const double h = 1e-3;
    CurveFrame f;
    f.p = poly_.pointAtFraction(s);
    f.t = (poly_.pointAtFraction(std::min(s + h, 1.0)) - poly_.pointAtFraction(std::max(s - h, 0.0)))
              .normalized();
    f.lateral = Vector3d::UnitY();
    f.up = f.t.cross(f.lateral).normalized();
    return f;
  }

 private:
  NurbsCurve curve_;
  ArcLengthPolyline poly_;
};

// ---- tongue ---------------------------------------------------------------------------------

// Cross-section of the tongue at distance d_tip from the curve's tip end and d_root from its
// root end: half-width, height above the curve (dorsum), depth below it.
struct Section {
  double half_width, top, bottom;
};
Section tongueSection(double d_tip, double d_root) {
  const double body = smoothstep(0.0, 32.0, d_tip);
  const double root = smoothstep(0.0, 25.0, d_root);
  Section s;
  s.half_width = (8.5 + 14.5 * body) * (0.82 + 0.18 * root);
  s.top = kDorsumOffsetMm * (0.75 + 0.25 * body);
  // Deep enough that the tongue, its sides narrowed to the room between the teeth
  // (halfWidthWithinArches), keeps an adult volume (~41 cm³).
  s.bottom = (4.0 + 22.0 * smoothstep(0.0, 42.0, d_tip)) * (0.85 + 0.15 * root);
  return s;
}

// The tongue's underside fans out from the genial tubercle behind the chin (like genioglossus),
// so that a deep section cannot fold over itself in the concave bend of the curve.
const Vector3d kFanCentreMm(-14.0, 0.0, -30.0);

double halfWidthWithinArches(double half_width, double x);

// Ring of the section at frame f: dorsum offsets along f.up, underside offsets towards the fan
// centre, lateral offsets kept within the dental arches at the vertex's place along x; scaled by
// `scale` about the section's centre (for the caps).
Ring tongueRing(const CurveFrame& f, const Section& s, double scale, int m) {
  const Vector3d to_fan = kFanCentreMm - f.p;
  const Vector3d down = to_fan.normalized();
  const double bottom = std::min(s.bottom, 0.8 * to_fan.norm());
  const Vector3d centre = f.p + 0.5 * (s.top * f.up + bottom * down);
  Ring ring(m);
  for (int k = 0; k < m; ++k) {
    const double a = 2.0 * kPi * k / m;
    const double c = std::cos(a), si = std::sin(a);
    // Dorsum: a gentle midline groove; underside: flatter.
    const double groove = 1.0 - 0.12 * std::exp(-std::pow(c / 0.25, 2));
    const Vector3d vert = si >= 0.0 ? Vector3d(s.top * groove * signedPow(si, 0.9) * f.up)
                                    : Vector3d(bottom * std::pow(-si, 0.6) * down);
    const double lat = std::copysign(
        halfWidthWithinArches(s.half_width * std::pow(std::abs(c), 0.8), f.p.x() + vert.x()), c);
    const Vector3d p = f.p + lat * f.lateral + vert;
    ring[k] = (centre + scale * (p - centre)).cast<float>();
  }
  return ring;
}

Vector3d tongueSectionCentre(const CurveFrame& f, const Section& s) {
  const Vector3d to_fan = kFanCentreMm - f.p;
  return f.p + 0.5 * (s.top * f.up + std::min(s.bottom, 0.8 * to_fan.norm()) * to_fan.normalized());
}

// ---- teeth ----------------------------------------------------------------------------------

enum class ToothKind { Incisor, Canine, Premolar, Molar };
struct ToothSpec {
  ToothKind kind;
  double mesiodistal, buccolingual, crown_height;
};

// Adds one tooth: centre c on the arch at occlusal level, mesiodistal direction t, buccal
// direction b, crown growing from the gum (at `gum_z` offset along `up` from c) towards c.
// `up` points from the occlusal plane towards the gum (+z for upper teeth, −z for lower).
void addTooth(MeshBuilder& mb, const Vector3d& c_occlusal, const Vector3d& t, const Vector3d& b,
              const Vector3d& up, const ToothSpec& spec, double tilt_mm) {
  const int m = 20, rows = 8, cap_rows = 5;
  const double a0 = spec.mesiodistal / 2 * 0.92, b0 = spec.buccolingual / 2;
  const double h = spec.crown_height;
  auto sectionPoint = [&](double ang, double ha, double hb) {
    const double ca = std::cos(ang), sa = std::sin(ang);
    return std::pair<double, double>{ha * signedPow(ca, 0.6), hb * signedPow(sa, 0.6)};
  };
  // Cusp relief on the occlusal surface at normalised section coordinates (u, v).
  auto relief = [&](double u, double v) {
    auto bump = [](double du, double dv, double s) { return std::exp(-(du * du + dv * dv) / s); };
    switch (spec.kind) {
      case ToothKind::Incisor: return 0.3 * (1.0 - u * u);
      case ToothKind::Canine: return 2.2 * bump(u, v, 0.35);
      case ToothKind::Premolar: return 1.6 * bump(u, v - 0.45, 0.15) + 1.1 * bump(u, v + 0.45, 0.15);
      case ToothKind::Molar:
        return 1.5 * (bump(u - 0.5, v - 0.45, 0.1) + bump(u + 0.5, v - 0.45, 0.1) +
                      bump(u - 0.5, v + 0.45, 0.1) + bump(u + 0.5, v + 0.45, 0.1)) -
               0.3 * bump(u, v, 0.2);
    }
    return 0.0;
  };
  // The crown's most occlusal point (a cusp tip or the incisal edge) lies on the occlusal level:
  // shift the tooth towards the gum by the deepest relief of its occlusal cap.
  double deepest = 0.0;
  for (int r = 1; r <= cap_rows + 1; ++r) {
    const double rr = 1.0 - double(r) / (cap_rows + 1);
    for (int k = 0; k < m; ++k) {
      const double ang = 2.0 * kPi * k / m;
      const double u = rr * signedPow(std::cos(ang), 0.6), v = rr * signedPow(std::sin(ang), 0.6);
      deepest = std::max(deepest, relief(u, v) + 0.6 * (1.0 - rr * rr));
    }
  }
  const Vector3d c = c_occlusal + deepest * up;
  std::vector<Ring> rings;
  const double root_depth = 2.0;  // hidden in the gum
  for (int r = 0; r <= rows; ++r) {
    const double w = double(r) / rows;  // 0 at the gum (plus root), 1 at the occlusal rim
    const double height = (h + root_depth) * (1.0 - w);  // from the occlusal level
    double ha = a0 * (0.78 + 0.22 * std::sin(kPi * std::min(w * 1.15, 1.0)));
    double hb = b0 * (0.8 + 0.2 * std::sin(kPi * std::min(w * 1.1, 1.0)));
    if (spec.kind == ToothKind::Incisor) hb *= 1.0 - 0.7 * std::pow(w, 1.6);
    if (spec.kind == ToothKind::Canine) hb *= 1.0 - 0.35 * std::pow(w, 2.0);
    Ring ring(m);
    for (int k = 0; k < m; ++k) {
      const auto [u, v] = sectionPoint(2.0 * kPi * k / m, ha, hb);
      const double lean = -tilt_mm * (1.0 - w);  // the gum end leans lingually
      const Vector3d p = c + u * t + (v + lean) * b + height * up;
      ring[k] = p.cast<float>();
    }
    rings.push_back(ring);
  }
  // Occlusal cap: shrinking rings carrying the cusp relief.
  double ha_rim = a0 * (0.78 + 0.22 * std::sin(kPi * std::min(1.15, 1.0)));
  double hb_rim = b0 * (0.8 + 0.2 * std::sin(kPi * std::min(1.1, 1.0)));
  if (spec.kind == ToothKind::Incisor) hb_rim *= 0.3;
  if (spec.kind == ToothKind::Canine) hb_rim *= 0.65;
  for (int r = 1; r <= cap_rows; ++r) {
    const double rr = 1.0 - double(r) / (cap_rows + 1);
    Ring ring(m);
    for (int k = 0; k < m; ++k) {
      const double ang = 2.0 * kPi * k / m;
      const auto [u, v] = sectionPoint(ang, ha_rim * rr, hb_rim * rr);
      const double un = u / std::max(ha_rim, 1e-9), vn = v / std::max(hb_rim, 1e-9);
      const double dz = -relief(un, vn) - 0.6 * (1.0 - rr * rr);
      const Vector3d p = c + u * t + v * b + dz * up;
      ring[k] = p.cast<float>();
    }
    rings.push_back(ring);
  }
  const Vector3f top = (c + (h + root_depth) * up).cast<float>();
  const Vector3f tip = (c - (relief(0, 0) + 0.6) * up).cast<float>();
  const int first = mb.triangleCount();
  mb.addRingStack(rings, &top, &tip);
  mb.orientOutward(first);
}

// Elliptic dental arch: u in [−1, 1] from right to left molar; front at u = 0.
struct Arch {
  double front_x, depth, half_width;
  Vector3d point(double u) const {
    const double a = u * kPi / 2;
    return {front_x - depth * (1.0 - std::cos(a)), half_width * std::sin(a), 0.0};
  }
  Vector3d tangent(double u) const {  // towards increasing u (to the left side)
    return (point(u + 1e-4) - point(u - 1e-4)).normalized();
  }
  Vector3d buccal(double u) const {  // horizontal, outward
    const Vector3d t = tangent(u);
    return Vector3d(t.y(), -t.x(), 0.0).normalized();
  }
  // Arch parameter at arc length s from the front (s >= 0 to the left, < 0 to the right).
  double paramAtArcLength(double s) const {
    const int steps = 2000;
    double acc = 0.0, sign = s < 0 ? -1.0 : 1.0;
    Vector3d prev = point(0.0);
    for (int i = 1; i <= steps; ++i) {
      const double u = sign * double(i) / steps;
      const Vector3d p = point(u);
      acc += (p - prev).norm();
      if (acc >= std::abs(s)) return u;
      prev = p;
    }
    return sign;
  }
};

// Teeth along both halves of the arch; incisors raised by incisor_raise_mm towards the
// occlusal direction (overbite of the lower incisors).
void addDentalArch(MeshBuilder& mb, const Arch& arch, const std::vector<ToothSpec>& teeth,
                   const Vector3d& up, double incisor_raise_mm, double incisor_tilt) {
  for (double side : {1.0, -1.0}) {
    double s = 0.0;
    for (std::size_t i = 0; i < teeth.size(); ++i) {
      const ToothSpec& spec = teeth[i];
      const double centre_s = s + spec.mesiodistal / 2;
      s += spec.mesiodistal + 0.3;
      const double u = arch.paramAtArcLength(side * centre_s);
      Vector3d c = arch.point(u);
      c -= (i < 2 ? incisor_raise_mm : 0.0) * up;
      const Vector3d t = side * arch.tangent(u);
      const Vector3d b = arch.buccal(u);
      const double tilt = i < 2 ? incisor_tilt : 0.8;
      addTooth(mb, c, t, b, up, spec, tilt);
    }
  }
}

// A swept tube along `path` (open ends closed by poles), section given per path index as
// (half-thickness along `thin`, half-width along t × thin, vertical offset).
void addSweep(MeshBuilder& mb, const std::vector<Vector3d>& path,
              const std::vector<Vector3d>& thin_dirs, const std::vector<Eigen::Vector2d>& half,
              int m, double exponent) {
  std::vector<Ring> rings;
  const int n = static_cast<int>(path.size());
  for (int i = 0; i < n; ++i) {
    const Vector3d t =
        (path[std::min(i + 1, n - 1)] - path[std::max(i - 1, 0)]).normalized();
    Vector3d thin = thin_dirs[i] - thin_dirs[i].dot(t) * t;
    thin.normalize();
    const Vector3d wide = t.cross(thin).normalized();
    Ring ring(m);
    for (int k = 0; k < m; ++k) {
      const double a = 2.0 * kPi * k / m;
      const Vector3d p = path[i] + half[i].x() * signedPow(std::cos(a), exponent) * thin +
                         half[i].y() * signedPow(std::sin(a), exponent) * wide;
      ring[k] = p.cast<float>();
    }
    rings.push_back(ring);
  }
  // Rounded end caps: poles pushed out along the end tangents.
  const Vector3d t0 = (path[0] - path[1]).normalized();
  const Vector3d t1 = (path[n - 1] - path[n - 2]).normalized();
  const Vector3f p0 = (path[0] + 0.6 * std::min(half[0].x(), half[0].y()) * t0).cast<float>();
  const Vector3f p1 =
      (path[n - 1] + 0.6 * std::min(half[n - 1].x(), half[n - 1].y()) * t1).cast<float>();
  const int first = mb.triangleCount();
  mb.addRingStack(rings, &p0, &p1);
  mb.orientOutward(first);
}

Arch upperArch() { return {-1.5, 44.0, 25.5}; }
Arch lowerArch() { return {-4.5, 42.0, 23.5}; }

// How far the teeth (and, under them, the mandible body) reach lingually from the arch curve at
// arch parameter u: a front tooth's half-thickness plus its lingual lean, growing to a molar's
// (half of 10–11 mm, plus the 0.8 mm lean of its gum end).
double lingualReachMm(double u) { return 4.0 + 2.3 * smoothstep(0.3, 0.7, std::abs(u)); }

// Half-width of the free space between the left and right teeth of `arch` at head-frame x: the
// arch curve moved lingually by lingualReachMm. Behind the arch's end it runs on straight as far
// as the last molar's distal face (kMolarPastArchEndMm further back), then opens by
// kOpeningBehindMolars mm per mm, as the mandible body turns out towards the gonial angle (and
// the maxilla ends); in front of the arch's lingual front it is 0.
constexpr double kMolarPastArchEndMm = 5.0, kOpeningBehindMolars = 0.6;
double lingualHalfWidthMm(const Arch& arch, double x) {
  auto inner = [&](double u) -> Vector3d { return arch.point(u) - lingualReachMm(u) * arch.buccal(u); };
  if (x >= inner(0.0).x()) return 0.0;
  const Vector3d end = inner(1.0);
  if (x <= end.x())
    return end.y() + kOpeningBehindMolars * std::max(0.0, end.x() - kMolarPastArchEndMm - x);
  double lo = 0.0, hi = 1.0;  // inner(u).x falls with u
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (inner(mid).x() > x ? lo : hi) = mid;
  }
  return inner(0.5 * (lo + hi)).y();
}

// The tongue at rest lies inside both dental arches, kTeethClearanceMm off the lingual faces
// of the teeth: its sides rest beside the molars, not in them (a tongue vertex deep in a tooth
// is pushed out of the tooth's far side by any distance-field collision). A smooth (p-norm)
// minimum of a vertex's own lateral offset and the room at its x, so that the sides stay free
// of creases, the midline stays on it, and offsets well inside the room stay as they are.
// The room closes at the arches' lingual front, but the tip (4 mm half-width there) lies below
// the incisors' crowns and behind them, clear of them as it was: the room never pinches it below
// kTipRoomMm (else vertices of the tip cap would merge on the midline).
constexpr double kTeethClearanceMm = 0.75, kTipRoomMm = 5.0;
double halfWidthWithinArches(double half_width, double x) {
  const double room = std::max(
      kTipRoomMm,
      std::min(lingualHalfWidthMm(upperArch(), x), lingualHalfWidthMm(lowerArch(), x)) - kTeethClearanceMm);
  if (half_width <= 0.0) return 0.0;
  constexpr double p = 8.0;
  return half_width * room / std::pow(std::pow(half_width, p) + std::pow(room, p), 1.0 / p);
}

}  // namespace

RigDescription demoRigDescription() {
  RigDescription d;
  d.curve.order = 4;
  d.curve.points_mm = {{-64.0, 0.0, -30.0}, {-60.0, 0.0, -8.0}, {-49.0, 0.0, 3.5},
                       {-34.0, 0.0, 3.5},   {-23.0, 0.0, -1.0}, {-15.0, 0.0, -6.5}};
  d.curve.resolution = 16;
  d.curve.jaw_carried = {0};
  d.hooks = {{"T3", {1}, 0.5, FalloffShape::None, 0.0},
             {"T3", {2}, 1.0, FalloffShape::None, 0.0},
             {"T2", {3}, 1.0, FalloffShape::None, 0.0},
             {"T1", {4, 5}, 1.0, FalloffShape::None, 0.0}};
  d.chain.bone_count = 8;
  d.chain.stretch = StretchMode::FitCurve;
  d.chain.xz_scale = XzScaleMode::None;
  d.envelope.radius_head_mm = 3.0;
  d.envelope.radius_tail_mm = 3.0;
  d.envelope.falloff_mm = 26.0;
  d.jaw.sensor = "jaw";
  d.jaw.fitted = true;
  d.jaw.pivot_mm = {-85.0, 0.0, 20.0};
  d.jaw.axis = Vector3d::UnitY();
  // Bind pose: coils on the dorsum midline at 12, 27, 45 mm behind the tongue tip, which the tip
  // cap puts kTipCapMm past the curve's end.
  const BindCurve curve(d);
  const double len = curve.length();
  const std::pair<const char*, double> coils[] = {
      {"T1", 12.0 - kTipCapMm}, {"T2", 27.0 - kTipCapMm}, {"T3", 45.0 - kTipCapMm}};
  for (const auto& [name, back] : coils) {
    const CurveFrame f = curve.at(1.0 - back / len);
    const Section s = tongueSection(back, len - back);
    d.bind_pose_mm.push_back({name, f.p + s.top * 0.88 * f.up});
  }
  // Jaw coil on the labial face of the lower central incisors, 4 mm below their edge.
  const Arch lower = lowerArch();
  d.bind_pose_mm.push_back({"jaw", lower.point(0.0) + Vector3d(1.9, 0.0, -2.5)});
  return d;
}

TriMesh demoTongue(const RigDescription& rig, int ring_vertices, int body_rings) {
  const BindCurve curve(rig);
  const double len = curve.length();
  const int m = ring_vertices, tip_rings = 7, root_rings = 5;
  std::vector<Ring> rings;
  // Root cap (before the curve start), the body along the curve, the tip cap past its end.
  const CurveFrame f0 = curve.at(0.0), f1 = curve.at(1.0);
  const Section s0 = tongueSection(len, 0.0), s1 = tongueSection(0.0, len);
  const double root_cap = 5.0, tip_cap = kTipCapMm;
  for (int r = 0; r < root_rings; ++r) {
    const double phi = (kPi / 2) * double(r + 1) / (root_rings + 1);  // pole → equator
    CurveFrame f = f0;
    f.p = f0.p - root_cap * std::cos(phi) * f0.t;
    rings.push_back(tongueRing(f, s0, std::sin(phi), m));
  }
  for (int r = 0; r <= body_rings; ++r) {
    const double s = double(r) / body_rings;
    rings.push_back(tongueRing(curve.at(s), tongueSection((1.0 - s) * len, s * len), 1.0, m));
  }
  for (int r = 0; r < tip_rings; ++r) {
    const double phi = (kPi / 2) * double(r + 1) / (tip_rings + 1);  // equator → pole
    CurveFrame f = f1;
    f.p = f1.p + tip_cap * std::sin(phi) * f1.t;
    rings.push_back(tongueRing(f, s1, std::cos(phi), m));
  }
  // The poles sit at the centres of the cap sections.
  CurveFrame root_end = f0, tip_end = f1;
  root_end.p = f0.p - root_cap * f0.t;
  tip_end.p = f1.p + tip_cap * f1.t;
  const Vector3f root_pole = tongueSectionCentre(root_end, s0).cast<float>();
  const Vector3f tip_pole = tongueSectionCentre(tip_end, s1).cast<float>();
  MeshBuilder mb;
  mb.addRingStack(rings, &root_pole, &tip_pole);
  mb.orientOutward(0);
  return mb.build();
}

TriMesh demoMaxilla() {
  MeshBuilder mb;
  const Arch arch = upperArch();
  const std::vector<ToothSpec> teeth = {
      {ToothKind::Incisor, 8.6, 7.0, 10.5}, {ToothKind::Incisor, 6.6, 6.2, 9.0},
      {ToothKind::Canine, 7.6, 8.0, 10.0},  {ToothKind::Premolar, 7.0, 9.0, 8.2},
      {ToothKind::Premolar, 6.6, 9.0, 7.6}, {ToothKind::Molar, 10.2, 11.0, 7.2},
      {ToothKind::Molar, 9.2, 10.5, 6.8}};
  addDentalArch(mb, arch, teeth, Vector3d::UnitZ(), 0.0, 2.5);  // incisal edges at z = 0
  // Alveolar ridge (gum) along the arch, above the crowns.
  std::vector<Vector3d> path, thin;
  std::vector<Eigen::Vector2d> half;
  const int n = 61;
  for (int i = 0; i < n; ++i) {
    const double u = -1.04 + 2.08 * i / (n - 1);
    Vector3d p = arch.point(u);
    const double front = std::exp(-u * u / 0.05);
    p.z() = 11.5 + 1.0 * front;
    p -= (1.0 + 1.5 * front) * arch.buccal(u);
    path.push_back(p);
    thin.push_back(Vector3d::UnitZ());
    half.push_back({4.0, 6.5});
  }
  addSweep(mb, path, thin, half, 20, 0.8);
  // Hard palate: from the ridge's lingual side up to the vault on the midline.
  std::vector<Ring> rows;
  const int nu = 41, nv = 16;
  for (int i = 0; i < nu; ++i) {
    const double u = -1.02 + 2.04 * i / (nu - 1);
    Vector3d ridge = arch.point(u) - 6.5 * arch.buccal(u);
    ridge.z() = 10.0;
    const Vector3d mid(ridge.x(), 0.0, 10.5 + 7.5 * smoothstep(-4.0, -28.0, ridge.x()));
    Ring row(nv);
    for (int j = 0; j < nv; ++j) {
      const double v = double(j) / (nv - 1);
      Vector3d p = ridge + v * (mid - ridge);
      p.z() = ridge.z() + (mid.z() - ridge.z()) * std::pow(std::sin(v * kPi / 2), 0.7);
      row[j] = p.cast<float>();
    }
    rows.push_back(row);
  }
  const int first = mb.triangleCount();
  mb.addGrid(rows);
  mb.orientTowards(first, -Eigen::Vector3f::UnitZ());  // facing the tongue
  return mb.build();
}

TriMesh demoMandible() {
  MeshBuilder mb;
  const Arch arch = lowerArch();
  const std::vector<ToothSpec> teeth = {
      {ToothKind::Incisor, 5.4, 6.0, 9.0},  {ToothKind::Incisor, 5.9, 6.4, 9.5},
      {ToothKind::Canine, 7.0, 7.8, 11.0},  {ToothKind::Premolar, 7.0, 8.0, 8.5},
      {ToothKind::Premolar, 7.2, 8.4, 8.0}, {ToothKind::Molar, 11.0, 10.5, 7.5},
      {ToothKind::Molar, 10.5, 10.0, 7.0}};
  // Lower incisors overlap the uppers by 1.5 mm (overbite), behind them (overjet).
  addDentalArch(mb, arch, teeth, -Vector3d::UnitZ(), 1.5, 1.5);
  // One sweep: right condyle, down the ramus, round the gonial angle, forward along the body under
  // the teeth, round the chin, back along the left body and up to the left condyle.
  std::vector<Vector3d> path, thin;
  std::vector<Eigen::Vector2d> half;
  auto push = [&](const Vector3d& p, const Vector3d& th, double ht, double hw) {
    path.push_back(p);
    thin.push_back(th.normalized());
    half.push_back({ht, hw});
  };
  auto bodyPoint = [&](double u) {
    const double front = std::exp(-u * u / 0.06);
    Vector3d p = arch.point(u) + 0.8 * front * arch.buccal(u);
    p.z() = -19.0 - 2.0 * front;
    return p;
  };
  auto side = [&](double sgn, bool outward) {
    const Vector3d condyle(-86.0, sgn * 47.0, 18.0), ramus(-84.0, sgn * 46.5, -6.0),
        angle(-82.0, sgn * 45.0, -30.0);
    const Vector3d body_end = bodyPoint(sgn);
    const Vector3d lateral(0.0, sgn, 0.0);
    std::vector<std::pair<Vector3d, std::pair<Vector3d, Eigen::Vector2d>>> pts;
    for (int i = 0; i <= 6; ++i) {  // condyle → ramus
      const double w = double(i) / 6;
      pts.push_back({condyle + w * (ramus - condyle), {lateral, {4.0, 7.0 + 7.0 * w}}});
    }
    for (int i = 1; i <= 10; ++i) {  // quadratic Bézier round the angle
      const double w = double(i) / 10;
      const Vector3d p = (1 - w) * (1 - w) * ramus + 2 * w * (1 - w) * angle + w * w * body_end;
      const Vector3d th = ((1 - w) * lateral + w * arch.buccal(sgn)).normalized();
      pts.push_back({p, {th, {4.0 + 1.0 * w, 14.0 - 1.5 * w}}});
    }
    if (!outward) std::reverse(pts.begin(), pts.end());
    for (const auto& [p, rest] : pts) push(p, rest.first, rest.second.x(), rest.second.y());
  };
  side(-1.0, true);
  const int nb = 40;
  for (int i = 1; i < nb; ++i) {
    const double u = -1.0 + 2.0 * double(i) / nb;
    const double front = std::exp(-u * u / 0.06);
    push(bodyPoint(u), arch.buccal(u), 5.0 + 1.5 * front, 12.5 + 1.5 * front);
  }
  side(1.0, false);
  addSweep(mb, path, thin, half, 20, 0.7);
  return mb.build();
}

DemoAssets makeDemoAssets() {
  DemoAssets a;
  a.rig = demoRigDescription();
  a.tongue = demoTongue(a.rig);
  a.maxilla = demoMaxilla();
  a.mandible = demoMandible();
  return a;
}

RigDescription defaultRigDescription(const DemoAssets& assets) {
  RigDescription d = assets.rig;
  d.collision = CollisionDescription{};
  d.collision.enabled = true;
  d.pins = PinDescription{};
  d.pins.enabled = true;
  return d;
}

}  // namespace emalive::core::rig::assets
