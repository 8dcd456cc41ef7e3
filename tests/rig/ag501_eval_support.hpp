#pragma once
// The rig evaluation of Steiner, Richmond & Ouni (2013) on real movement, shared by
// bench/rig_eval_ag501.cpp (prints the tables) and tests/rig/ag501_eval_test.cpp (asserts them);
// docs/rig-evaluation.md describes the method.
//
// 1. Read an AG501 sweep (.pos), head-correct every sample as `emalive solve --head-corrected`
//    does (reference rule of the ag501-greek layout on the first sample whose reference coils
//    are solved, then a rigid fit of the reference coils per sample), keep TT, TD, TB.
// 2. Bind pose: the per-coordinate median of the first N samples.
// 3. Registration (the paper's manual cross-modal registration, done here by a fit): a rigid
//    transform taking the head frame into the rig's frame, a pitch about the lateral axis and a
//    midsagittal translation (coils' mean y onto the midline), fitted so that the three bind
//    coils lie on the tongue surface, where the real coils are glued.
// 4. Every sample drives the rig; the corresponding vertex of a coil is the rest-mesh vertex
//    nearest the coil's (registered) bind position. Per coil and axis (head-frame axes: x
//    anterior, y left, z up): Pearson r between the coil's and the vertex's trajectories; the
//    mean coil-vertex distance (raw: the paper's "visible offset"), and the same after removing
//    the bind-time offset (tracking error of the displacements).
#include "protocol/formats/pos_stream.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/rig/rig.hpp"
#include "server/core/rig/surface_point.hpp"
#include "server/core/sim/sensor_layout.hpp"
#include "server/core/solve/head_frame.hpp"
#include "server/core/solve/head_tracker.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace emalive::test::ag501 {

constexpr std::array<const char*, 3> kCoils{"TT", "TD", "TB"};
constexpr int kBindSamples = 250;  // 1 s at 250 Hz

struct Sweep {
  double rate_hz = 0;
  std::vector<Eigen::Matrix3d> coils_mm;  // per sample, columns kCoils, head frame; NaN = missing
  int unfitted = 0;                       // samples without a head fit
};

inline Sweep readHeadCorrectedSweep(const std::string& path) {
  const core::SensorLayout layout = core::ag501GreekLayout();
  std::array<int, 3> channel{};
  for (std::size_t k = 0; k < kCoils.size(); ++k) {
    channel[k] = -1;
    for (int c = 0; c < layout.channelCount(); ++c)
      if (layout.channels[c].name == kCoils[k]) channel[k] = c;
    if (channel[k] < 0) throw std::runtime_error(std::string("layout lacks coil ") + kCoils[k]);
  }
  auto readAll = [&](auto&& perSample) {
    protocol::PosStreamReader reader(path);
    std::vector<protocol::PosRecord> rec(reader.header().channels);
    std::vector<core::CoilPose> poses(rec.size());
    while (reader.next(rec.data())) {
      for (std::size_t c = 0; c < rec.size(); ++c) {
        const auto& r = rec[c];
        core::CoilPose p{{r.x_mm, r.y_mm, r.z_mm}, core::axisFromAngles_deg(r.phi_deg, r.theta_deg)};
        poses[c] = p.valid() ? p : core::CoilPose::missing();
      }
      if (!perSample(poses, reader.header().rate_hz)) break;
    }
  };
  std::optional<core::HeadFrame> frame;
  readAll([&](const std::vector<core::CoilPose>& poses, double) {
    frame = core::headFrameFromReferences(layout, poses);
    return !frame;
  });
  if (!frame) throw std::runtime_error(path + ": no sample has both reference coils");
  const core::HeadTracker tracker(*frame);
  Sweep sweep;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  readAll([&](const std::vector<core::CoilPose>& poses, double rate) {
    sweep.rate_hz = rate;
    const core::HeadFit fit = tracker.fit(poses);
    Eigen::Matrix3d m = Eigen::Matrix3d::Constant(nan);
    if (fit.ok) {
      for (int k = 0; k < 3; ++k) {
        const core::CoilPose h = core::HeadTracker::toHead(fit, poses[channel[k]]);
        if (h.valid()) m.col(k) = h.pos_mm;
      }
    } else {
      ++sweep.unfitted;
    }
    sweep.coils_mm.push_back(m);
    return true;
  });
  return sweep;
}

// Per-coordinate median of the first `n` samples (missing values skipped).
inline Eigen::Matrix3d medianBindPose(const Sweep& sweep, int n) {
  Eigen::Matrix3d bind;
  const int count = std::min<int>(n, static_cast<int>(sweep.coils_mm.size()));
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 3; ++a) {
      std::vector<double> v;
      for (int i = 0; i < count; ++i)
        if (std::isfinite(sweep.coils_mm[i](a, k))) v.push_back(sweep.coils_mm[i](a, k));
      if (v.empty()) throw std::runtime_error("no valid bind sample for a coil");
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      bind(a, k) = v[v.size() / 2];
    }
  return bind;
}

// Rigid transform taking points `from` (columns) onto `to` in the least-squares sense.
inline Eigen::Isometry3d kabsch(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to) {
  const Eigen::Vector3d cf = from.rowwise().mean(), ct = to.rowwise().mean();
  const Eigen::Matrix3d h = (from.colwise() - cf) * (to.colwise() - ct).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  t.translation() = ct - t.linear() * cf;
  return t;
}

inline int nearestVertex(const Eigen::Matrix3Xf& v, const Eigen::Vector3d& p) {
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < v.cols(); ++i) {
    const double d = (v.col(i).cast<double>() - p).squaredNorm();
    if (d < best_d) best_d = d, best = i;
  }
  return best;
}

// Registration head frame -> rig frame (see the header comment). `rig_bind` holds the rig
// file's bind positions of kCoils (columns), `bind_head` the measured ones.
inline Eigen::Isometry3d registerToRig(const Eigen::Matrix3d& bind_head, const Eigen::Matrix3d& rig_bind,
                                       const core::rig::TriMesh& tongue) {
  // The coils sit near the midsagittal plane in both frames (head frame and rig frame: x
  // anterior, y left, z up), so the registration is a pitch about y and a translation in x, z,
  // with the coils' mean y put on the mesh midline (y = 0). Start: centroid onto the rig's bind
  // centroid. Unknowns (pitch, x, z) against three residuals, the signed distances of the coils
  // to the tangent planes at their nearest vertices: Gauss-Newton with Levenberg-Marquardt
  // damping and step acceptance.
  const Eigen::Vector3d centre = bind_head.rowwise().mean();
  auto transform = [&](const Eigen::Vector3d& q) {  // q = (pitch rad, x mm, z mm)
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d target(q[1], 0.0, q[2]);
    t.translation() = target - t.linear() * centre;
    return t;
  };
  auto residuals = [&](const Eigen::Vector3d& q, Eigen::Matrix3d* j) {
    const Eigen::Isometry3d t = transform(q);
    Eigen::Vector3d r;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = t * Eigen::Vector3d(bind_head.col(k));
      const int v = nearestVertex(tongue.positions_mm, p);
      const Eigen::Vector3d n = tongue.normals.col(v).cast<double>().normalized();
      r[k] = n.dot(p - tongue.positions_mm.col(v).cast<double>());
      if (j) {
        const Eigen::Vector3d arm = p - Eigen::Vector3d(q[1], 0.0, q[2]);
        (*j)(k, 0) = n.dot(Eigen::Vector3d::UnitY().cross(arm));
        (*j)(k, 1) = n.x();
        (*j)(k, 2) = n.z();
      }
    }
    return r;
  };
  const Eigen::Vector3d rig_centre = rig_bind.rowwise().mean();
  Eigen::Vector3d q(0.0, rig_centre.x(), rig_centre.z());
  double lambda = 1e-2;
  Eigen::Matrix3d j;
  Eigen::Vector3d r = residuals(q, &j);
  for (int iter = 0; iter < 100 && r.norm() > 1e-7; ++iter) {
    const Eigen::Matrix3d a = j.transpose() * j + lambda * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d trial = q - a.ldlt().solve(j.transpose() * r);
    Eigen::Matrix3d jt;
    const Eigen::Vector3d rt = residuals(trial, &jt);
    if (rt.norm() < r.norm()) {
      q = trial, r = rt, j = jt;
      lambda = std::max(lambda * 0.3, 1e-9);
    } else {
      lambda *= 10.0;
    }
  }
  return transform(q);
}

using core::rig::SurfacePoint;

// How one mesh point follows one coil over a sweep.
struct Tracking {
  double bind_gap_mm = 0;          // coil to the point in the rig evaluated at the bind pose
  std::array<double, 3> r{};       // Pearson per axis (head frame x, y, z)
  double mean_offset_mm = 0;       // mean |point - coil| (the paper's offset)
  double mean_tracking_mm = 0;     // mean |(point - point_bind) - (coil - coil_bind)|
  double max_tracking_mm = 0;
  std::array<double, 3> rms_tracking_mm{};  // per axis, of the displacement difference
  double mean_r() const { return (r[0] + r[1] + r[2]) / 3.0; }
};

struct CoilFigures {
  std::string coil;
  int vertex = -1;                   // the nearest rest vertex (the paper's "corresponding vertex")
  double rest_gap_mm = 0;            // that vertex to the coil on the rest mesh (bind_gap: at the bind frame)
  std::array<double, 3> range_mm{};  // coil's range of motion per axis (max - min)
  Tracking nearest;                  // that vertex
  Tracking attached;                 // the surface point nearest the coil at bind, carried by its triangle
  Eigen::Vector3d bind_rig_mm = Eigen::Vector3d::Zero();  // registered bind position (rig frame)
};

struct SweepFigures {
  int samples = 0;  // samples evaluated (all three coils valid)
  // Coil pins (0 without): the largest anchor residual they corrected per frame, max and mean.
  double max_pin_correction_mm = 0, mean_pin_correction_mm = 0;
  std::array<CoilFigures, 3> coils;
  Eigen::Isometry3d head_to_rig = Eigen::Isometry3d::Identity();
  double meanR(bool attached = false) const {
    double s = 0;
    for (const auto& c : coils) s += (attached ? c.attached : c.nearest).mean_r();
    return s / 3.0;
  }
  double minR(bool attached = false) const {
    double m = 1;
    for (const auto& c : coils)
      for (double r : (attached ? c.attached : c.nearest).r) m = std::min(m, r);
    return m;
  }
};

inline double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n, mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Accumulates one point's trajectory against its coil's.
class TrackAccumulator {
 public:
  void add(const Eigen::Vector3d& coil, const Eigen::Vector3d& point, const Eigen::Vector3d& coil_bind,
           const Eigen::Vector3d& point_bind) {
    for (int a = 0; a < 3; ++a) coil_[a].push_back(coil[a]), point_[a].push_back(point[a]);
    t_.mean_offset_mm += (point - coil).norm();
    const Eigen::Vector3d e = (point - point_bind) - (coil - coil_bind);
    for (int a = 0; a < 3; ++a) t_.rms_tracking_mm[a] += e[a] * e[a];
    const double tr = e.norm();
    t_.mean_tracking_mm += tr;
    t_.max_tracking_mm = std::max(t_.max_tracking_mm, tr);
  }
  Tracking finish(double bind_gap_mm) {
    const double n = static_cast<double>(coil_[0].size());
    t_.bind_gap_mm = bind_gap_mm;
    t_.mean_offset_mm /= n;
    t_.mean_tracking_mm /= n;
    for (int a = 0; a < 3; ++a) {
      t_.r[a] = pearson(coil_[a], point_[a]);
      t_.rms_tracking_mm[a] = std::sqrt(t_.rms_tracking_mm[a] / n);
    }
    return t_;
  }
  const std::vector<double>& coil(int axis) const { return coil_[axis]; }

 private:
  std::array<std::vector<double>, 3> coil_, point_;
  Tracking t_;
};

// Binds `rig` (whose sensors must include kCoils) on the sweep and evaluates every sample.
inline SweepFigures evaluateSweep(core::rig::Rig& rig, const Sweep& sweep, const Eigen::Matrix3d& rig_bind,
                                  int bind_samples = kBindSamples) {
  const Eigen::Matrix3d bind_head = medianBindPose(sweep, bind_samples);
  const Eigen::Isometry3d to_rig = registerToRig(bind_head, rig_bind, rig.tongueRest());
  const Eigen::Isometry3d to_head = to_rig.inverse();
  std::array<int, 3> slot{};
  for (int k = 0; k < 3; ++k) {
    slot[k] = rig.sensorIndex(kCoils[k]);
    if (slot[k] < 0) throw std::runtime_error(std::string("rig does not read coil ") + kCoils[k]);
  }
  Eigen::Matrix3Xd coils = rig.bindPose();  // other slots (none expected) keep their bind
  for (int k = 0; k < 3; ++k) coils.col(slot[k]) = to_rig * Eigen::Vector3d(bind_head.col(k));
  rig.bind(coils);

  SweepFigures f;
  f.head_to_rig = to_rig;
  const Eigen::Matrix3Xf& rest = rig.tongueRest().positions_mm;
  std::array<SurfacePoint, 3> surface;
  // Bind references: the rig evaluated at the bind pose (the rest mesh, unless coil pins close
  // the bind-time coil-surface gap).
  core::rig::RigFrame frame = rig.makeFrame();
  rig.evaluate(coils, frame);
  const Eigen::Matrix3Xf& at_bind = frame.tongue_pos_mm;
  std::array<Eigen::Vector3d, 3> vertex_bind, surface_bind;  // head frame
  for (int k = 0; k < 3; ++k) {
    CoilFigures& c = f.coils[k];
    c.coil = kCoils[k];
    c.bind_rig_mm = coils.col(slot[k]);
    c.vertex = nearestVertex(rest, c.bind_rig_mm);
    surface[k] = core::rig::nearestSurfacePoint(rig.tongueRest(), c.bind_rig_mm);
    c.rest_gap_mm = (rest.col(c.vertex).cast<double>() - c.bind_rig_mm).norm();
    vertex_bind[k] = to_head * Eigen::Vector3d(at_bind.col(c.vertex).cast<double>());
    surface_bind[k] = to_head * surface[k].on(at_bind);
  }
  std::array<TrackAccumulator, 3> nearest, attached;
  for (const Eigen::Matrix3d& s : sweep.coils_mm) {
    if (!s.allFinite()) continue;
    for (int k = 0; k < 3; ++k) coils.col(slot[k]) = to_rig * Eigen::Vector3d(s.col(k));
    rig.evaluate(coils, frame);
    ++f.samples;
    f.max_pin_correction_mm = std::max(f.max_pin_correction_mm, static_cast<double>(frame.pin_max_correction_mm));
    f.mean_pin_correction_mm += frame.pin_max_correction_mm;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = to_head * Eigen::Vector3d(frame.tongue_pos_mm.col(f.coils[k].vertex).cast<double>());
      nearest[k].add(s.col(k), v, bind_head.col(k), vertex_bind[k]);
      attached[k].add(s.col(k), to_head * surface[k].on(frame.tongue_pos_mm), bind_head.col(k), surface_bind[k]);
    }
  }
  if (f.samples > 0) f.mean_pin_correction_mm /= f.samples;
  for (int k = 0; k < 3; ++k) {
    CoilFigures& c = f.coils[k];
    c.nearest = nearest[k].finish((vertex_bind[k] - bind_head.col(k)).norm());
    c.attached = attached[k].finish((surface_bind[k] - bind_head.col(k)).norm());
    for (int a = 0; a < 3; ++a) {
      const auto [lo, hi] = std::minmax_element(nearest[k].coil(a).begin(), nearest[k].coil(a).end());
      c.range_mm[a] = *hi - *lo;
    }
  }
  return f;
}

}  // namespace emalive::test::ag501
