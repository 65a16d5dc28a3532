#include "visp_dot2.hpp"

#include <vector>

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpImage.h>

namespace ibvs::visp_bridge {
namespace {

vpImage<unsigned char> to_vp_image(const std::uint8_t* pixels, int width, int height, int stride) {
  vpImage<unsigned char> I(static_cast<unsigned>(height), static_cast<unsigned>(width));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) I[y][x] = pixels[y * stride + x];
  return I;
}

vpDot2 quiet_dot() {
  vpDot2 dot;
  dot.setGraphics(false);
  dot.setComputeMoments(true);
  return dot;
}

void write_cog(const vpDot2& dot, double& u, double& v) {
  const vpImagePoint cog = dot.getCog();
  u = cog.get_u();
  v = cog.get_v();
}

}  // namespace

bool visp_dot2_centre(const std::uint8_t* pixels, int width, int height, double seed_u,
                      double seed_v, double& u, double& v) {
  Dot2Tracker tracker(1);
  const int frame = tracker.add_frame(pixels, width, height, width);
  const double seed[2] = {seed_u, seed_v};
  double centre[2] = {0, 0};
  if (!tracker.initialise(frame, seed, centre)) return false;
  u = centre[0];
  v = centre[1];
  return true;
}

struct Dot2Tracker::Impl {
  std::vector<vpImage<unsigned char>> frames;
  std::vector<vpDot2> dots;
};

Dot2Tracker::Dot2Tracker(int dots) : impl_(std::make_unique<Impl>()) {
  for (int i = 0; i < dots; ++i) impl_->dots.push_back(quiet_dot());
}

Dot2Tracker::~Dot2Tracker() = default;

int Dot2Tracker::add_frame(const std::uint8_t* pixels, int width, int height, int stride) {
  impl_->frames.push_back(to_vp_image(pixels, width, height, stride));
  return static_cast<int>(impl_->frames.size()) - 1;
}

bool Dot2Tracker::initialise(int frame, const double* seeds, double* centres) {
  const vpImage<unsigned char>& I = impl_->frames[static_cast<std::size_t>(frame)];
  try {
    for (std::size_t i = 0; i < impl_->dots.size(); ++i) {
      impl_->dots[i].initTracking(I, vpImagePoint(seeds[2 * i + 1], seeds[2 * i]));
      write_cog(impl_->dots[i], centres[2 * i], centres[2 * i + 1]);
    }
  } catch (...) {
    return false;
  }
  return true;
}

bool Dot2Tracker::track(int frame, double* centres) {
  const vpImage<unsigned char>& I = impl_->frames[static_cast<std::size_t>(frame)];
  try {
    for (std::size_t i = 0; i < impl_->dots.size(); ++i) {
      impl_->dots[i].track(I);
      write_cog(impl_->dots[i], centres[2 * i], centres[2 * i + 1]);
    }
  } catch (...) {
    return false;
  }
  return true;
}

}  // namespace ibvs::visp_bridge
