// A narrow bridge to ViSP's vpDot2, compiled on its own as C++17 (ViSP 3.5's headers do not
// compile as C++20). Used only by the accuracy comparison.
#pragma once

#include <cstdint>

namespace ibvs::tools {

/// Runs vpDot2::initTracking at the seed pixel on a contiguous 8-bit frame and writes its centre
/// of gravity. False when vpDot2 finds no dot (it throws; the exception stays inside).
bool visp_dot2_centre(const std::uint8_t* pixels, int width, int height, double seed_u, double seed_v, double& u,
                      double& v);

}  // namespace ibvs::tools
