#pragma once
// A small morph-target basis for a deforming mesh (the tongue of `emalive animate`,
// docs/animate.md): every frame's vertex offsets from the base mesh are approximated as
//
//   offset_f ≈ mean + Σ_k weights(f, k) · component_k,   k < K,
//
// a PCA of the frames × 3V offset matrix, with the smallest K whose worst vertex position
// error (Euclidean, over every vertex of every frame, against the exact offsets) is at most
// max_error. The PCA is a randomized range finder (Halko, Martinsson & Tropp 2011) over frames
// streamed through a callback, so memory stays O((frames + 3V) · L) with L = cap + oversampling,
// never frames × 3V (5 minutes at 50 Hz of a 3122-vertex tongue would be 1.1 GB in doubles).
// Rather than growing K one component at a time (a pass each), one evaluation pass measures the
// worst error for every k up to the sketch width, exactly, and K is the smallest k that meets
// the bound.
// Normals are not a PCA of their own: glTF blends a target's NORMAL with the same weights as
// its POSITION, so the normal components are the least-squares fit of the normal offsets to
// the position weights (the best normals those weights allow).
#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace emalive::core::anim {

struct MorphBasisOptions {
  double max_error = 0.05;      // worst vertex position error allowed (the offsets' unit, e.g. mm)
  int max_components = 128;     // cap on K
  int oversampling = 10;        // sketch columns beyond the cap (accuracy of the range finder)
  int max_power_iterations = 1; // subspace iterations added while the cap misses max_error ...
  double power_iteration_gap = 2;  // ... by at most this factor (a wider gap is no subspace error)
  std::uint64_t seed = 1;       // of the Gaussian test matrix: the result is deterministic

  // Empty when usable, else what is wrong.
  std::string validate() const;
};

// Fills frame f's offsets from the base mesh, positions and normals (3 × vertices each; the
// matrices come sized). Called in increasing f, every frame once per pass: 3 passes when a
// narrow first sketch (32 components + oversampling) meets the bound, 3 more for the full width
// (the cap), 3 more per power iteration (MorphBasis::passes).
using MorphFrameSource = std::function<void(std::size_t frame, Eigen::Matrix3Xd& d_positions, Eigen::Matrix3Xd& d_normals)>;

struct MorphBasis {
  Eigen::Matrix3Xd mean_positions, mean_normals;  // the mean offset: a target of weight 1 throughout
  std::vector<Eigen::Matrix3Xd> positions;        // K orthonormal position components (as 3V vectors)
  std::vector<Eigen::Matrix3Xd> normals;          // their normal components (least squares)
  Eigen::MatrixXd weights;                        // frames × K
  double max_error = 0;            // worst vertex position error of the chosen K, all frames
  std::vector<double> max_error_by_components;  // [k]: the worst error with k components, k = 0..L
  bool meets_bound = false;        // max_error <= options.max_error (false: K is the cap)
  int passes = 0;                  // passes over the frames
  int power_iterations = 0;

  int components() const { return static_cast<int>(positions.size()); }
};

// Throws std::invalid_argument for invalid options or no frames/vertices. When even the cap
// (after the power iterations) misses max_error, returns the cap with meets_bound false: the
// caller decides (emalive animate reports it).
MorphBasis fitMorphBasis(std::size_t frames, std::size_t vertices, const MorphFrameSource& source,
                         const MorphBasisOptions& options = {});

}  // namespace emalive::core::anim
