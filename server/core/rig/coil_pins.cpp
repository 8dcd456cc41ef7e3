#include "server/core/rig/coil_pins.hpp"

#include "server/core/rig/rig_error.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <string>

namespace emalive::core::rig {

namespace {

// Wendland's φ₃,₁(q) = (1 − q)⁴ (4q + 1) for q = r / R < 1, else 0 (C², positive definite in 3-D).
double wendland(double r, double radius) {
  const double q = r / radius;
  if (q >= 1.0) return 0.0;
  const double s = 1.0 - q;
  return s * s * s * s * (4.0 * q + 1.0);
}

// ∇φ at offset d = x − a: φ'(r) d / r = −20 (1 − q)³ d / R².
Eigen::Vector3d wendlandGradient(const Eigen::Vector3d& d, double radius) {
  const double q = d.norm() / radius;
  if (q >= 1.0) return Eigen::Vector3d::Zero();
  const double s = 1.0 - q;
  return (-20.0 * s * s * s / (radius * radius)) * d;
}

// A triangle's frame: its two edges and its normal scaled to a length (so a uniformly scaled
// triangle has a uniformly scaled frame). F_current · F_rest⁻¹ is the triangle's deformation
// gradient.
template <typename Positions>
Eigen::Matrix3d triangleFrame(const Positions& p, const SurfacePoint& s) {
  const Eigen::Vector3d a = p.col(s.vertex[0]).template cast<double>();
  const Eigen::Vector3d e1 = p.col(s.vertex[1]).template cast<double>() - a;
  const Eigen::Vector3d e2 = p.col(s.vertex[2]).template cast<double>() - a;
  const Eigen::Vector3d n = e1.cross(e2);
  Eigen::Matrix3d f;
  f << e1, e2, n / std::sqrt(std::max(n.norm(), 1e-300));
  return f;
}

}  // namespace

CoilPins::CoilPins(const TriMesh& rest, const std::vector<int>& slots, const Eigen::Matrix3Xd& bind_mm,
                   const PinSettings& settings) {
  if (!(settings.radius_mm > 0.0) || !std::isfinite(settings.radius_mm))
    throw RigError("pins.radius_mm: must be > 0");
  if (!(settings.snap_mm >= 0.0) || !std::isfinite(settings.snap_mm))
    throw RigError("pins.snap_mm: must be >= 0");
  if (rest.triangleCount() == 0) throw RigError("pins: the tongue has no triangles to pin");
  const double radius = settings.radius_mm;
  const int count = static_cast<int>(slots.size());
  for (int j = 0; j < count; ++j) {
    Pin pin;
    pin.slot = slots[j];
    const Eigen::Vector3d coil = bind_mm.col(pin.slot);
    pin.anchor = nearestSurfacePoint(rest, coil);
    const Eigen::Vector3d gap = coil - pin.anchor.on(rest.positions_mm);
    pin.bind_gap_mm = gap.norm();
    pin.kept_gap_mm = pin.bind_gap_mm > settings.snap_mm
                          ? Eigen::Vector3d(gap * (1.0 - settings.snap_mm / pin.bind_gap_mm))
                          : Eigen::Vector3d::Zero();
    pins_.push_back(pin);
    const Eigen::Matrix3d f = triangleFrame(rest.positions_mm, pin.anchor);
    // A degenerate anchor triangle has no deformation gradient: its normals are left uncorrected
    // by that pin's gradient mapping (identity).
    rest_frame_inv_.push_back(std::abs(f.determinant()) > 1e-12 ? Eigen::Matrix3d(f.inverse())
                                                                : Eigen::Matrix3d::Identity());
  }
  // The anchors' kernel matrix, as the mesh carries it: an anchor moves by the barycentric
  // blend of its triangle's vertex corrections, so K(a, b) = Σ_i w_ai φ_b(x_i) (not φ_b at the
  // anchor itself), which makes every anchor land on its target exactly. Coinciding anchors make
  // it singular: the pseudo-inverse then spreads the mean of their residuals.
  std::vector<Eigen::Vector3d> anchor_rest(count);
  for (int j = 0; j < count; ++j) anchor_rest[j] = pins_[j].anchor.on(rest.positions_mm);
  Eigen::MatrixXd k(count, count);
  for (int a = 0; a < count; ++a)
    for (int b = 0; b < count; ++b) {
      k(a, b) = 0.0;
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d x = rest.positions_mm.col(pins_[a].anchor.vertex[i]).cast<double>();
        k(a, b) += pins_[a].anchor.weight[i] * wendland((x - anchor_rest[b]).norm(), radius);
      }
    }
  kernel_inverse_ = k.completeOrthogonalDecomposition().pseudoInverse();

  vertex_begin_.push_back(0);
  for (int v = 0; v < rest.vertexCount(); ++v) {
    const Eigen::Vector3d x = rest.positions_mm.col(v).cast<double>();
    bool touched = false;
    for (int j = 0; j < count; ++j) {
      const Eigen::Vector3d d = x - anchor_rest[j];
      const double phi = wendland(d.norm(), radius);
      if (phi <= 0.0) continue;
      influences_.push_back({j, static_cast<float>(phi), wendlandGradient(d, radius).cast<float>()});
      touched = true;
    }
    if (touched) {
      vertices_.push_back(v);
      vertex_begin_.push_back(static_cast<int>(influences_.size()));
    }
  }
  residual_.resize(3, count);
  alpha_.resize(3, count);
  grad_map_.assign(count, Eigen::Matrix3f::Identity());
  alpha_f_.assign(count, Eigen::Vector3f::Zero());
}

PinStats CoilPins::apply(const Eigen::Matrix3Xd& coils_mm, Eigen::Matrix3Xf& positions,
                         Eigen::Matrix3Xf& normals) {
  PinStats stats;
  const int count = static_cast<int>(pins_.size());
  if (count == 0) return stats;
  for (int j = 0; j < count; ++j) {
    const Pin& pin = pins_[j];
    residual_.col(j) = coils_mm.col(pin.slot) - pin.kept_gap_mm - pin.anchor.on(positions);
    stats.max_correction_mm = std::max(stats.max_correction_mm, static_cast<float>(residual_.col(j).norm()));
    // ∇ in the deformed frame = J⁻ᵀ ∇ in the rest frame, J = F_now · F_rest⁻¹.
    const Eigen::Matrix3d j_now = triangleFrame(positions, pin.anchor) * rest_frame_inv_[j];
    grad_map_[j] = std::abs(j_now.determinant()) > 1e-12 ? Eigen::Matrix3f(j_now.inverse().transpose().cast<float>())
                                                         : Eigen::Matrix3f::Identity();
  }
  alpha_.noalias() = residual_ * kernel_inverse_.transpose();  // α = K⁻¹ r, per axis
  for (int j = 0; j < count; ++j) alpha_f_[j] = alpha_.col(j).cast<float>();
  for (std::size_t i = 0; i < vertices_.size(); ++i) {
    const int v = vertices_[i];
    const Eigen::Vector3f n = normals.col(v);
    Eigen::Vector3f move = Eigen::Vector3f::Zero(), tilt = Eigen::Vector3f::Zero();
    for (int k = vertex_begin_[i]; k < vertex_begin_[i + 1]; ++k) {
      const Influence& in = influences_[k];
      const Eigen::Vector3f& a = alpha_f_[in.pin];
      move += in.phi * a;
      tilt += a.dot(n) * (grad_map_[in.pin] * in.grad);
    }
    positions.col(v) += move;
    normals.col(v) = (n - tilt).normalized();
  }
  return stats;
}

}  // namespace emalive::core::rig
