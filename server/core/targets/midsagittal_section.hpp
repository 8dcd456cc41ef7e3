#pragma once
// The tongue's midsagittal section and its distance to a target contour, as the viewer computes
// them (web-client/src/geom/slice.js): the mesh cut by the plane y = y0 gives segments in (x, z);
// a contour's distance is taken from every endpoint of the live cut to the nearest target segment
// (mean and max), so the server's score and the viewer's readout agree.
#include <vector>

#include <Eigen/Core>

namespace emalive::core {

// Segments (x0, z0, x1, z1) where the triangles cross y = y0. positions: 3 x V, triangles: 3 x T.
std::vector<Eigen::Vector4d> midsagittalSection(const float* positions_xyz, int vertices,
                                                const Eigen::Matrix3Xi& triangles, double y0 = 0.0);

struct ContourDistance {
  double mean_mm;  // NaN when either side is empty
  double max_mm;
};
ContourDistance contourDistance(const std::vector<Eigen::Vector4d>& live, const std::vector<Eigen::Vector4d>& target);

}  // namespace emalive::core
