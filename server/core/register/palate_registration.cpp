#include "server/core/register/palate_registration.hpp"
#include "protocol/math_constants.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

namespace emalive::core::registration {

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

struct Candidate {
  Isometry3d S;  // head -> scan
  double cost = 0;
  bool far_origin = false;  // the head origin lies farther than incisor_max_mm from the scan
  bool reversed = false;    // the arch is back to front (ArchWidths)
};

// Head-frame x of the scan's most anterior vertex under S (head -> scan): the upper incisors' labial
// face, a few mm in front of the origin, for a scan the right way round.
double anteriorExtent(const Eigen::Matrix3Xd& vertices, const Isometry3d& S) {
  const Isometry3d T = S.inverse();
  double x = -std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < vertices.cols(); ++v) x = std::max(x, T.linear().row(0).dot(vertices.col(v)) + T.translation().x());
  return x;
}

// A reversed arch ranks last: it is intrinsic to the scan, whereas the origin depends on how the
// head frame was defined (a bite plate's front sensor, a reference coil on the gum).
bool better(const Candidate& x, const Candidate& y) {
  if (x.reversed != y.reversed) return !x.reversed;
  if (x.far_origin != y.far_origin) return !x.far_origin;
  return x.cost < y.cost;
}

Candidate rank(const Eigen::Matrix3Xd& vertices, const Isometry3d& S, double cost, const PalateRegistrationOptions& o) {
  const bool far = std::abs(anteriorExtent(vertices, S)) > o.incisor_max_mm;
  return {S, cost, far, o.rank_by_arch && archWidths(vertices, S.inverse(), o.arch_width_percentile).reversed()};
}

// Spread between the (1 - p) and p percentiles of y (0 when empty); ranks symmetric (k, n-1-k),
// so that the spread of -y is that of y.
double spread(std::vector<double> y, double p) {
  if (y.empty()) return 0;
  const std::size_t last = y.size() - 1;
  const auto lo = std::min(static_cast<std::size_t>(std::lround(std::min(p, 1 - p) * double(last))), last / 2);
  const std::size_t hi = last - lo;
  std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(hi), y.end());
  const double y_hi = y[hi];
  std::nth_element(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(lo), y.end());
  return y_hi - y[lo];
}

std::string mm(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v << " mm";
  return s.str();
}

// Head-frame points pinned onto the scan's symmetry plane: the contour projected onto the head's
// midsagittal plane, 10 mm above and below too, so that roll is held as well as yaw.
std::vector<Vector3d> planePoints(const std::vector<Vector3d>& contour, double y_mid) {
  std::vector<Vector3d> out;
  const std::size_t step = std::max<std::size_t>(1, contour.size() / 20);
  for (std::size_t i = 0; i < contour.size(); i += step)
    for (double dz : {-10.0, 0.0, 10.0}) out.push_back({contour[i].x(), y_mid, contour[i].z() + dz});
  return out;
}

}  // namespace

ArchWidths archWidths(const Eigen::Matrix3Xd& vertices, const Isometry3d& T, double percentile) {
  ArchWidths w;
  if (vertices.cols() == 0) return w;
  const Eigen::Matrix3Xd head = T * vertices;
  const double x_min = head.row(0).minCoeff(), x_max = head.row(0).maxCoeff(), quarter = 0.25 * (x_max - x_min);
  std::vector<double> front, back;
  for (Eigen::Index v = 0; v < head.cols(); ++v) {
    if (head(0, v) >= x_max - quarter) front.push_back(head(1, v));
    if (head(0, v) <= x_min + quarter) back.push_back(head(1, v));
  }
  w.front_mm = spread(std::move(front), percentile);
  w.back_mm = spread(std::move(back), percentile);
  return w;
}

FitStats fitStats(const std::vector<double>& d, double inlier_mm) {
  FitStats s;
  s.points = static_cast<int>(d.size());
  if (d.empty()) return s;
  double sum2 = 0, in2 = 0;
  for (double v : d) {
    sum2 += v * v;
    s.max_mm = std::max(s.max_mm, v);
    if (v <= inlier_mm) ++s.inliers, in2 += v * v;
  }
  s.rms_mm = std::sqrt(sum2 / double(d.size()));
  s.inlier_rms_mm = s.inliers ? std::sqrt(in2 / s.inliers) : 0.0;
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size() / 2;
  s.median_mm = sorted.size() % 2 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  return s;
}

PalateRegistration registerPalate(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles,
                                  const std::vector<Vector3d>& contour, const PalateRegistrationOptions& o) {
  PalateRegistration out;
  if (static_cast<int>(contour.size()) < o.min_contour_points) {
    out.failure = RegistrationFailure::TooFewContourPoints;
    out.message = "the palate contour has " + std::to_string(contour.size()) + " points, at least " +
                  std::to_string(o.min_contour_points) + " are needed";
    return out;
  }
  const SurfaceIndex whole(vertices, triangles);
  out.symmetry = estimateSymmetryPlane(vertices, whole);
  const Plane& sym = out.symmetry.plane;

  // The scan's midline centroid (vertices within the band), projected onto its symmetry plane.
  Vector3d mid = Vector3d::Zero();
  int mid_count = 0;
  for (Eigen::Index v = 0; v < vertices.cols(); ++v)
    if (std::abs(sym.signedDistance(vertices.col(v))) <= o.region.band_mm) mid += vertices.col(v), ++mid_count;
  if (mid_count == 0) {
    out.failure = RegistrationFailure::NoPalateRegion;
    out.message = "no part of the maxilla lies within " + mm(o.region.band_mm) +
                  " of its symmetry (midsagittal) plane: no palate vault to fit the contour to";
    return out;
  }
  mid /= mid_count;
  mid -= sym.signedDistance(mid) * sym.normal;

  Vector3d c_mean = Vector3d::Zero();
  for (const Vector3d& c : contour) c_mean += c;
  c_mean /= double(contour.size());
  PlaneRows rows{sym, planePoints(contour, c_mean.y())};

  // In-plane basis of the scan's symmetry plane.
  const Vector3d u1 = sym.normal.unitOrthogonal(), u2 = sym.normal.cross(u1);
  IcpOptions coarse = o.icp;
  coarse.max_iterations = o.coarse_iterations;
  std::vector<Candidate> candidates;
  int best_region = 0;
  for (int sign : {1, -1}) {
    for (int r = 0; r < o.rotation_starts; ++r) {
      const double th = kTwoPi * r / o.rotation_starts;
      const Vector3d a = std::cos(th) * u1 + std::sin(th) * u2, lat = double(sign) * sym.normal;
      Eigen::Matrix3d R;  // head -> scan: x -> a, y -> lat, z -> a x lat
      R << a, lat, a.cross(lat);
      const std::vector<int> region = selectPalateRegion(vertices, triangles, sym, R * -Vector3d::UnitZ(), o.region);
      best_region = std::max(best_region, static_cast<int>(region.size()));
      if (static_cast<int>(region.size()) < o.min_region_triangles) continue;
      const SurfaceIndex surface(vertices, triangles, region);
      for (double dx : o.shift_x_mm) {
        for (double dz : o.shift_z_mm) {
          Isometry3d S = Isometry3d::Identity();
          S.linear() = R;
          S.translation() = mid + R * (Vector3d(dx, 0, dz) - c_mean);
          const IcpResult res = rigidIcp(contour, surface, S, coarse, &rows);
          candidates.push_back(rank(vertices, res.S, res.cost, o));
          ++out.starts;
        }
      }
    }
  }
  if (candidates.empty()) {
    out.failure = RegistrationFailure::NoPalateRegion;
    out.message = "the maxilla has no palate region: at most " + std::to_string(best_region) +
                  " triangles within " + mm(o.region.band_mm) + " of its symmetry plane face down into the mouth (" +
                  std::to_string(o.min_region_triangles) + " needed) in any orientation tried";
    return out;
  }
  std::sort(candidates.begin(), candidates.end(), better);
  candidates.resize(std::min<std::size_t>(candidates.size(), static_cast<std::size_t>(std::max(1, o.refined_starts))));

  IcpResult best;
  Candidate best_rank{Isometry3d::Identity(), std::numeric_limits<double>::infinity(), true, true};
  for (const Candidate& c : candidates) {
    IcpResult res;
    Isometry3d S = c.S;
    int region_size = 0;
    // Two rounds: the region follows the refined orientation.
    for (int round = 0; round < 2; ++round) {
      const std::vector<int> region =
          selectPalateRegion(vertices, triangles, sym, S.linear() * -Vector3d::UnitZ(), o.region);
      region_size = static_cast<int>(region.size());
      if (region_size < o.min_region_triangles) break;
      res = rigidIcp(contour, SurfaceIndex(vertices, triangles, region), S, o.icp, &rows);
      S = res.S;
    }
    if (region_size < o.min_region_triangles) continue;
    const Candidate refined = rank(vertices, res.S, res.cost, o);
    if (best.distance_mm.empty() || better(refined, best_rank)) {
      best = res;
      best_rank = refined;
      out.region_triangles = region_size;
    }
  }
  if (best.distance_mm.empty()) {
    out.failure = RegistrationFailure::NoPalateRegion;
    out.message = "the maxilla's palate region vanished while refining the fit";
    return out;
  }
  out.T_head_mesh = best.S.inverse();
  out.origin_distance_mm = anteriorExtent(vertices, best.S);
  out.arch = archWidths(vertices, out.T_head_mesh, o.arch_width_percentile);
  out.arch_reversed = out.arch.reversed();
  if (out.arch_reversed && o.rank_by_arch)
    out.warning = "every fit found puts the maxilla back to front (its front quarter, " + mm(out.arch.front_mm) +
                  " wide, is wider than its back quarter, " + mm(out.arch.back_mm) +
                  "): the contour does not match this palate, or the scan is not a maxilla";
  out.converged = best.converged;
  out.iterations = best.iterations;
  out.distance_mm = best.distance_mm;
  out.fit = fitStats(best.distance_mm, o.inlier_mm);
  const FitStats& f = out.fit;
  const std::string summary = "rms " + mm(f.rms_mm) + ", median " + mm(f.median_mm) + ", max " + mm(f.max_mm) + ", " +
                              std::to_string(f.inliers) + "/" + std::to_string(f.points) + " points within " +
                              mm(o.inlier_mm);
  const std::string unconverged = best.converged ? "" : ", and the fit did not converge";
  if (f.inliers < o.min_inlier_fraction * f.points) {
    out.failure = RegistrationFailure::ResidualTooLarge;
    out.message = "only " + std::to_string(f.inliers) + " of " + std::to_string(f.points) + " contour points lie within " +
                  mm(o.inlier_mm) + " of the palate after the fit (" + summary + "); at least " +
                  std::to_string(int(std::ceil(o.min_inlier_fraction * 100))) + " % are needed" + unconverged;
  } else if (f.inlier_rms_mm > o.max_rms_mm) {
    out.failure = RegistrationFailure::ResidualTooLarge;
    out.message = "the fit residual of the inliers, " + mm(f.inlier_rms_mm) + ", exceeds " + mm(o.max_rms_mm) + " (" +
                  summary + ")" + unconverged;
  } else if (!best.converged) {
    out.failure = RegistrationFailure::NotConverged;
    out.message = "the ICP fit did not converge in " + std::to_string(o.icp.max_iterations) + " iterations (" + summary + ")";
  }
  return out;
}

}  // namespace emalive::core::registration
