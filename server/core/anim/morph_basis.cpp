#include "server/core/anim/morph_basis.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace emalive::core::anim {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Frames are gathered into blocks of columns so that every product below is a matrix-matrix
// product (GEMM) instead of one matrix-vector product per frame.
constexpr Index kBlock = 32;
// Components of the first, narrow sketch (plus the oversampling).
constexpr Index kFirstComponents = 32;

using BlockFn = std::function<void(Index first, const Eigen::Ref<const MatrixXd>& d_pos,
                                   const Eigen::Ref<const MatrixXd>& d_nrm)>;

// One pass over the frames: fn(first, P, N) with P, N 3V × count, column j = frame first + j
// (x0 y0 z0 x1 ...).
void forEachBlock(std::size_t frames, std::size_t vertices, const MorphFrameSource& source, const BlockFn& fn) {
  const Index d = static_cast<Index>(3 * vertices);
  Eigen::Matrix3Xd dp(3, static_cast<Index>(vertices)), dn(3, static_cast<Index>(vertices));
  MatrixXd P(d, kBlock), N(d, kBlock);
  Index first = 0, filled = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    source(f, dp, dn);
    if (dp.cols() != static_cast<Index>(vertices) || dn.cols() != static_cast<Index>(vertices))
      throw std::invalid_argument("morph basis: frame " + std::to_string(f) + " has " + std::to_string(dp.cols()) +
                                  " vertices, expected " + std::to_string(vertices));
    P.col(filled) = Eigen::Map<const VectorXd>(dp.data(), d);
    N.col(filled) = Eigen::Map<const VectorXd>(dn.data(), d);
    if (++filled == kBlock || f + 1 == frames) {
      fn(first, P.leftCols(filled), N.leftCols(filled));
      first += filled;
      filled = 0;
    }
  }
}

// An orthonormal basis of the columns of A (thin Householder Q).
MatrixXd orthonormalColumns(const MatrixXd& A) {
  const Eigen::HouseholderQR<MatrixXd> qr(A);
  return qr.householderQ() * MatrixXd::Identity(A.rows(), A.cols());
}

// The largest per-vertex Euclidean norm of a 3V residual.
double worstVertex(const VectorXd& r) {
  return std::sqrt(Eigen::Map<const Eigen::Matrix3Xd>(r.data(), 3, r.size() / 3).colwise().squaredNorm().maxCoeff());
}

}  // namespace

std::string MorphBasisOptions::validate() const {
  if (!(max_error > 0) || !std::isfinite(max_error)) return "max_error must be a positive finite distance";
  if (max_components < 1) return "max_components must be at least 1";
  if (oversampling < 0) return "oversampling must be >= 0";
  if (max_power_iterations < 0) return "max_power_iterations must be >= 0";
  if (!(power_iteration_gap >= 1)) return "power_iteration_gap must be >= 1";
  return {};
}

MorphBasis fitMorphBasis(std::size_t frames, std::size_t vertices, const MorphFrameSource& source,
                         const MorphBasisOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument("morph basis: " + why);
  if (frames == 0 || vertices == 0) throw std::invalid_argument("morph basis: needs at least one frame and one vertex");
  const Index n = static_cast<Index>(frames), d = static_cast<Index>(3 * vertices);
  // Sketch width: the cap plus oversampling, but never more than the rank can be.
  // Sketch widths: a narrow first try (smooth deformations need few components: the default
  // rig without its collision pass meets 0.05 mm with ~16), then the cap. Every product below
  // costs O(3V · L) per frame, so the narrow try makes the common case ~3× cheaper; a session
  // that needs more pays 3 extra passes.
  const Index cap_all = static_cast<Index>(options.max_components);
  const Index full = std::min<Index>({cap_all + options.oversampling, n, d});
  Index L = std::min<Index>({std::min<Index>(kFirstComponents, cap_all) + options.oversampling, n, d});
  MorphBasis out;
  VectorXd mu_p, mu_n;
  MatrixXd Y, Q, Z, W, V;
  std::vector<double> err;
  MatrixXd G, H;  // Wᵀ·W (L × L) and Wᵀ·N_c (L × 3V): the normal equations of the normals' fit
  Index K = 0;
  for (;;) {
    // Sketch pass: Y = A_c·Ω. The first one also takes the means, centring afterwards
    // (A_c·Ω = A·Ω - 1·(μᵀΩ)) so that one pass does both.
    MatrixXd omega(d, L);
    {
      std::mt19937_64 rng(options.seed + static_cast<std::uint64_t>(L));
      std::normal_distribution<double> gauss;
      for (Index j = 0; j < L; ++j)
        for (Index i = 0; i < d; ++i) omega(i, j) = gauss(rng);
    }
    const bool first_sketch = mu_p.size() == 0;
    VectorXd sum_p = VectorXd::Zero(d), sum_n = VectorXd::Zero(d);
    Y.resize(n, L);
    forEachBlock(frames, vertices, source, [&](Index first, const auto& P, const auto& N) {
      if (first_sketch) {
        sum_p += P.rowwise().sum();
        sum_n += N.rowwise().sum();
      }
      Y.middleRows(first, P.cols()).noalias() = P.transpose() * omega;
    });
    ++out.passes;
    if (first_sketch) {
      mu_p = sum_p / static_cast<double>(n);
      mu_n = sum_n / static_cast<double>(n);
    }
    const Eigen::RowVectorXd mu_omega = mu_p.transpose() * omega;
    Y.rowwise() -= mu_omega;
    omega.resize(0, 0);
    Q = orthonormalColumns(Y);
    Z.resize(d, L);
    W.resize(n, L);
    const Index cap = std::min<Index>(cap_all, L);

    for (int iteration = 0;; ++iteration) {
      // Z = A_cᵀ·Q: A_c ≈ Q·Zᵀ, whose right singular vectors approximate the principal axes.
      Z.setZero();
      forEachBlock(frames, vertices, source, [&](Index first, const auto& P, const auto&) {
        Z.noalias() += (P.colwise() - mu_p) * Q.middleRows(first, P.cols());
      });
      ++out.passes;
      const Eigen::BDCSVD<MatrixXd> svd(Z, Eigen::ComputeThinU);
      V = svd.matrixU();  // 3V × L, by decreasing singular value

      // Weights of all L components, the worst vertex error with k = 0..L of them (residuals
      // updated one component at a time), and the normals' normal equations.
      err.assign(static_cast<std::size_t>(L) + 1, 0.0);
      G = MatrixXd::Zero(L, L);
      H = MatrixXd::Zero(L, d);
      forEachBlock(frames, vertices, source, [&](Index first, const auto& P, const auto& N) {
        const MatrixXd Pc = P.colwise() - mu_p;
        const MatrixXd C = V.transpose() * Pc;  // L × count
        W.middleRows(first, P.cols()) = C.transpose();
        G.noalias() += C * C.transpose();
        H.noalias() += C * (N.colwise() - mu_n).transpose();
        VectorXd r(d);
        for (Index j = 0; j < Pc.cols(); ++j) {
          r = Pc.col(j);
          for (Index k = 0;; ++k) {
            err[static_cast<std::size_t>(k)] = std::max(err[static_cast<std::size_t>(k)], worstVertex(r));
            if (k == L) break;
            r.noalias() -= C(k, j) * V.col(k);
          }
        }
      });
      ++out.passes;
      K = cap;
      for (Index k = 0; k <= cap; ++k)
        if (err[static_cast<std::size_t>(k)] <= options.max_error) {
          K = k;
          break;
        }
      const double at_cap = err[static_cast<std::size_t>(K)];
      // Met, or a wider sketch to try, or a gap a subspace iteration cannot close (it refines
      // the leading subspace where singular values decay slowly; it does not add components).
      if (at_cap <= options.max_error || L < full || iteration >= options.max_power_iterations ||
          at_cap > options.power_iteration_gap * options.max_error)
        break;

      // One subspace iteration, Q = orth(A_c·orth(Z)).
      const MatrixXd Zq = orthonormalColumns(Z);
      forEachBlock(frames, vertices, source, [&](Index first, const auto& P, const auto&) {
        Y.middleRows(first, P.cols()).noalias() = (P.colwise() - mu_p).transpose() * Zq;
      });
      ++out.passes;
      Q = orthonormalColumns(Y);
      ++out.power_iterations;
    }
    if (err[static_cast<std::size_t>(K)] <= options.max_error || L >= full) break;
    L = full;  // the narrow sketch missed the bound: the full width
  }

  out.max_error_by_components = err;
  out.max_error = err[static_cast<std::size_t>(K)];
  out.meets_bound = out.max_error <= options.max_error;
  out.mean_positions = Eigen::Map<const Eigen::Matrix3Xd>(mu_p.data(), 3, static_cast<Index>(vertices));
  out.mean_normals = Eigen::Map<const Eigen::Matrix3Xd>(mu_n.data(), 3, static_cast<Index>(vertices));
  out.weights = W.leftCols(K);
  // Normal components B (K × 3V) minimising Σ_f |n_f - μ_n - Bᵀ w_f|²: (WᵀW)·B = Wᵀ·N_c. The
  // complete orthogonal decomposition also copes with a component whose weights all vanish.
  MatrixXd B;
  if (K > 0) B = G.topLeftCorner(K, K).completeOrthogonalDecomposition().solve(H.topRows(K));
  for (Index k = 0; k < K; ++k) {
    out.positions.emplace_back(Eigen::Map<const Eigen::Matrix3Xd>(V.col(k).data(), 3, static_cast<Index>(vertices)));
    const VectorXd b = B.row(k).transpose();
    out.normals.emplace_back(Eigen::Map<const Eigen::Matrix3Xd>(b.data(), 3, static_cast<Index>(vertices)));
  }
  return out;
}

}  // namespace emalive::core::anim
