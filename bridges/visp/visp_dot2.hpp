// A narrow bridge to ViSP's vpDot2, compiled on its own as C++17 (ViSP 3.5's headers do not
// compile as C++20). Its interface is ViSP-free (plain pixel arrays), so C++20 code can use it.
// Used by the accuracy comparison (examples/tools) and the tracking benchmark (benchmarks/).
#pragma once

#include <cstdint>
#include <memory>

namespace ibvs::visp_bridge {

/// Runs vpDot2::initTracking at the seed pixel on a contiguous 8-bit frame and writes its centre
/// of gravity. False when vpDot2 finds no dot (it throws; the exception stays inside).
bool visp_dot2_centre(const std::uint8_t* pixels, int width, int height, double seed_u,
                      double seed_v, double& u, double& v);

/// `dots` vpDot2 trackers over frames that are copied once into vpImages (add_frame), so that
/// track() times vpDot2::track alone, as a ViSP program that grabs into a vpImage runs it.
/// Every vpDot2 has setGraphics(false), setComputeMoments(true) and default precisions.
class Dot2Tracker {
 public:
  explicit Dot2Tracker(int dots);
  ~Dot2Tracker();
  Dot2Tracker(const Dot2Tracker&) = delete;
  Dot2Tracker& operator=(const Dot2Tracker&) = delete;

  /// Copies an 8-bit frame (row stride in bytes) and returns its index.
  int add_frame(const std::uint8_t* pixels, int width, int height, int stride);

  /// vpDot2::initTracking of dot i at seeds (u_i, v_i) [pixel] on frame `frame`; the centres of
  /// gravity go to centres (u_1, v_1, ...). False if vpDot2 threw for one of them.
  bool initialise(int frame, const double* seeds, double* centres);

  /// vpDot2::track of every dot on frame `frame`, centres as above. False if one threw.
  bool track(int frame, double* centres);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ibvs::visp_bridge
