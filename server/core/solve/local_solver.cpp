#include "server/core/solve/local_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace emalive::core {

namespace {

using Mat55 = Eigen::Matrix<double, 5, 5>;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat32 = Eigen::Matrix<double, 3, 2>;

// An orthonormal basis of the plane perpendicular to the unit vector o.
Mat32 tangentBasis(const Vec3& o) {
  const Vec3 a = o.cwiseAbs();
  Vec3 e = Vec3::Zero();
  if (a.x() <= a.y() && a.x() <= a.z()) {
    e.x() = 1;
  } else if (a.y() <= a.z()) {
    e.y() = 1;
  } else {
    e.z() = 1;
  }
  const Vec3 b1 = o.cross(e).normalized();
  Mat32 B;
  B.col(0) = b1;
  B.col(1) = o.cross(b1);
  return B;
}

}  // namespace

double rmsFromCost(double cost) { return std::sqrt(cost) * (2500.0 / std::sqrt(6.0)); }

LocalSolver::LocalSolver(const Ag500Model& model, const SolverOptions& options)
    : model_(model),
      max_iterations_(options.max_iterations),
      step_tolerance_mm_(options.step_tolerance_mm),
      step_tolerance_rad_(options.step_tolerance_rad),
      initial_damping_(options.initial_damping) {}

LocalSolution LocalSolver::solve(const Vec6& measured, const Vec6& cf, const SensorPose& start) const {
  LocalSolution out;
  Vec3 p = start.p_mm;
  Vec3 o = start.axis.normalized();
  Mat66 J6;
  Vec6 r = model_.amplitudes(p, o, cf, J6) - measured;
  double cost = r.squaredNorm();
  if (!std::isfinite(cost)) {
    out.pose = start;
    out.cost = cost;
    return out;
  }
  Eigen::Matrix<double, 6, 5> J;
  Mat32 B = tangentBasis(o);
  J.leftCols<3>() = J6.leftCols<3>();
  J.rightCols<2>() = J6.rightCols<3>() * B;
  Mat55 A = J.transpose() * J;
  Vec5 g = J.transpose() * r;
  double mu = -1, nu = 2;
  for (int it = 0; it < max_iterations_; ++it) {
    out.iterations = it + 1;
    // Marquardt scaling: damping proportional to diag(J^T J), floored so no direction is free.
    const double max_diag = A.diagonal().maxCoeff();
    if (mu < 0) mu = initial_damping_ * max_diag;
    const Vec5 D = A.diagonal().cwiseMax(1e-9 * max_diag);
    Mat55 Ad = A;
    Ad.diagonal() += mu * D;
    const Eigen::LLT<Mat55> llt(Ad);
    if (llt.info() != Eigen::Success) {
      mu *= nu, nu *= 2;
      continue;
    }
    const Vec5 d = -llt.solve(g);
    const bool small = d.head<3>().norm() < step_tolerance_mm_ && d.tail<2>().norm() < step_tolerance_rad_;
    const Vec3 p2 = p + d.head<3>();
    const Vec3 o2 = (o + B * d.tail<2>()).normalized();
    Mat66 J6n;
    const Vec6 r2 = model_.amplitudes(p2, o2, cf, J6n) - measured;
    const double cost2 = r2.squaredNorm();
    if (cost2 < cost) {  // false for NaN
      const double predicted = -g.dot(d) + mu * d.dot(D.cwiseProduct(d));
      const double rho = predicted > 0 ? (cost - cost2) / predicted : 0.5;
      const double t = 2 * rho - 1;
      mu *= std::max(1.0 / 3.0, 1 - t * t * t);
      nu = 2;
      p = p2, o = o2, r = r2, cost = cost2;
      B = tangentBasis(o);
      J.leftCols<3>() = J6n.leftCols<3>();
      J.rightCols<2>() = J6n.rightCols<3>() * B;
      A = J.transpose() * J;
      if (small) {
        out.converged = true;
        break;
      }
      g = J.transpose() * r;
    } else {
      // No improvement: at the minimum to rounding if the step was already tiny.
      if (small || !(mu < 1e30 * max_diag)) {
        out.converged = small;
        break;
      }
      mu *= nu, nu *= 2;
    }
  }
  out.pose.p_mm = p;
  out.pose.axis = o;
  out.cost = cost;
  out.normal = A;
  return out;
}

double positionSigmaPerUnitNoise(const Eigen::Matrix<double, 5, 5>& normal) {
  const Eigen::LLT<Mat55> llt(normal);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  // trace of the position block of N^-1 = sum over unit vectors e_k (k < 3) of |L^-1 e_k|^2.
  double trace = 0;
  for (int k = 0; k < 3; ++k) {
    Vec5 e = Vec5::Zero();
    e[k] = 1;
    trace += llt.matrixL().solve(e).squaredNorm();
  }
  return std::sqrt(trace);
}

}  // namespace emalive::core
