#pragma once
// PosRecord: one sensor's pose in one sample, exactly the seven float32 values per channel of the
// Carstens position files (AG500 .pos, AG50x .pos, normpos .txt).
//
// Units: millimetres in the Autokal frame; phi = azimuth in the x-y plane, theta = elevation, both
// degrees (MATLAB sph2cart: axis = (cos th cos ph, cos th sin ph, sin th)). rms is the solver's
// residual figure; extra is vendor/solver specific (TAPADM puts its exit flag there).
// NaN in any field means "missing / not computed" and is carried through every reader and writer.
namespace emalive::protocol {

struct PosRecord {
  float x_mm, y_mm, z_mm, phi_deg, theta_deg, rms, extra;
};

static_assert(sizeof(PosRecord) == 7 * sizeof(float), "PosRecord must be 7 packed floats");

constexpr int kPosValuesPerChannel = 7;

}  // namespace emalive::protocol
