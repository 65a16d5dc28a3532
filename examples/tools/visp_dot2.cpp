#include "visp_dot2.hpp"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpImage.h>

namespace ibvs::tools {

bool visp_dot2_centre(const std::uint8_t* pixels, int width, int height, double seed_u, double seed_v, double& u,
                      double& v) {
  vpImage<unsigned char> I(static_cast<unsigned>(height), static_cast<unsigned>(width));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) I[y][x] = pixels[y * width + x];
  vpDot2 dot;
  dot.setGraphics(false);
  dot.setComputeMoments(true);
  try {
    dot.initTracking(I, vpImagePoint(seed_v, seed_u));
  } catch (...) {
    return false;
  }
  const vpImagePoint cog = dot.getCog();
  u = cog.get_u();
  v = cog.get_v();
  return true;
}

}  // namespace ibvs::tools
