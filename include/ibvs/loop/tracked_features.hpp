// The vision module's dot tracker as the servo loop's feature extractor (loop::FeatureExtractor):
// frame → tracked dot centres [pixel] → normalized features s (eq 20-21, 45), with the lens's
// distortion undone (lens_distortion.hpp) when one is given. Until the dots are
// found it detects them in the whole frame and orders them like the desired features (N − 1 of
// them start the tracking, and the last joins when it shows); once
// tracked, a frame in which any dot is lost gives no features (the loop stops the robot), and when
// a dot was lost for a while the whole frame is searched again.
#pragma once

#include <array>
#include <cstddef>

#include "ibvs/camera.hpp"
#include "ibvs/hal/camera_frame.hpp"
#include "ibvs/lens_distortion.hpp"
#include "ibvs/types.hpp"
#include "ibvs/vision/dot_tracker.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::loop {

template <class S> struct TrackedFeaturesOptions {
  vision::TrackerCapacity capacity{640, 480};  ///< the largest frame the tracker takes [pixel]
  LensDistortion<S> lens{};                    ///< the camera's lens; none for an ideal pinhole
  vision::TrackerConfig<S> tracker{};
  /// Frames with a dot lost after which the whole frame is searched again (a dot that came back
  /// where the others did not predict it is found that way).
  int reacquire_after = 3;
};

template <class S, int N> class TrackedFeatures {
  static constexpr std::size_t M = static_cast<std::size_t>(N);

 public:
  /// `desired_pixels`: s* in pixels as the camera sees them, for the order of the dots when they
  /// are first found.
  TrackedFeatures(const Intrinsics<S>& camera, const Features<S, N>& desired_pixels,
                  const TrackedFeaturesOptions<S>& options = {})
      : camera_(camera),
        lens_(options.lens),
        tracker_(options.tracker, options.capacity),
        reacquire_after_(options.reacquire_after) {
    for (std::size_t i = 0; i < M; ++i)
      desired_[i] = desired_pixels.template segment<2>(2 * Eigen::Index(i));
  }

  /// True with `s` filled when all N dots were measured in `frame`. Allocates nothing.
  [[nodiscard]] bool operator()(const hal::CameraFrame& frame, Features<S, N>& s) {
    const vision::GrayImageView& image = frame.image;
    if (!tracker_.initialised() || lost_frames_ >= reacquire_after_) {
      last_init_ = tracker_.initialise(image, desired_);
      const bool partial = last_init_ == vision::InitStatus::partial;
      if (last_init_ != vision::InitStatus::ok && !partial) {
        ++lost_frames_;
        return false;
      }
      lost_frames_ = 0;
      ++acquisitions_;
      if (partial) return false;  // tracked from the next frame; the missing dot joins later
    } else if (tracker_.track(image) != vision::TrackingStatus::all_tracked) {
      ++lost_frames_;
      return false;
    }
    lost_frames_ = 0;
    last_undistort_ = undistorted_features<S, N>(tracker_.pixels(), camera_, lens_, s);
    return last_undistort_ == UndistortStatus::ok;
  }

  const vision::DotTracker<S, N>& tracker() const { return tracker_; }
  /// The dots' centres [pixel] of the last frame (lost dots keep their last centre).
  Features<S, N> pixels() const { return tracker_.pixels(); }
  /// What the last full-frame search said (ok once found).
  vision::InitStatus last_acquisition() const { return last_init_; }
  /// not_converged when the last frame's dots lay where the lens model has no inverse.
  UndistortStatus last_undistort() const { return last_undistort_; }
  /// How many times the dots were found by a full-frame search.
  long acquisitions() const { return acquisitions_; }

 private:
  Intrinsics<S> camera_;
  LensDistortion<S> lens_;
  vision::DotTracker<S, N> tracker_;
  std::array<Vec2<S>, M> desired_{};
  int reacquire_after_;
  int lost_frames_ = 0;
  long acquisitions_ = 0;
  vision::InitStatus last_init_ = vision::InitStatus::too_few_dots;
  UndistortStatus last_undistort_ = UndistortStatus::ok;
};

template <int N> using TrackedFeaturesf = TrackedFeatures<float, N>;
template <int N> using TrackedFeaturesd = TrackedFeatures<double, N>;

}  // namespace ibvs::loop
