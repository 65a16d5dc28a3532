// Parking as one object: each frame, the pose from the dots (planar_pose.hpp), fused with the
// wheel odometry (pose_filter.hpp), drives the parking law (park_law.hpp). While the wheels stand
// still the estimate is the fit of the frames' mean pixels, afresh: noise averages down in the
// pixels, where it is Gaussian, not in the poses, where the view and its flipped twin make it
// two-humped; and what was fused while driving (on odometry that motor lag and calibration errors
// make inconsistent) no longer sways the decision. The estimate starts only once the flipped view
// is clearly worse. The focal lengths are re-estimated from views (focal_scale.hpp): the mean at
// rest, and frames driving whose fit the filter rejected, each searched a few fits a frame.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>

#include "ibvs/kinematics.hpp"
#include "ibvs/park/park_law.hpp"
#include "ibvs/pose/focal_scale.hpp"
#include "ibvs/pose/planar_pose.hpp"
#include "ibvs/pose/pose_difference.hpp"
#include "ibvs/pose/pose_filter.hpp"
#include "ibvs/pose/target_layout.hpp"

namespace ibvs::park {

template <class S, int N> struct ParkingConfig {
  pose::TargetLayout<S, N> layout;  ///< the dots in metres, in the frame the goal is given in
  DiffDrive<S> robot{S(0.03), S(0.20)};
  CameraMount<S> mount = CameraMount<S>::forward_looking(Vec3<S>(S(0.1), S(0), S(0.2)));
  Intrinsics<S> camera{S(600), S(600), S(320), S(240)};
  pose::PlanarPoseOptions<S> pose{};
  pose::PoseFilterOptions<S> filter{};
  ParkOptions<S> law{};
  int command_delay_frames = 1;  ///< periods between a command and the wheels following it (0..7)
  int stop_frames = 2;        ///< periods the wheels take to stop once a stop reaches them (0..30)
  int max_rest_frames = 300;  ///< frames at rest averaged at most; older ones fade (≥ 1)
  S min_flip_margin = S(9);   ///< the flipped view must fit the mean this much worse (in σ²)
  /// σ of the camera's focal lengths relative to the true ones, the prior of their estimate at
  /// rest; 0 takes them as given.
  S focal_sigma = S(0.2);
};

/// One period of parking.
template <class S, int N> struct [[nodiscard]] ParkingStep {
  ParkCommand<S> park{};
  pose::PlanarPoseEstimate<S> measurement{};  ///< this frame's fit (status no_convergence if none)
  pose::PoseUpdate update = pose::PoseUpdate::rejected_fit;
  PoseBelief<S> belief{};  ///< the filter after this frame
  const Command<S>& command() const { return park.command; }
};

template <class S, int N> class Parking {
 public:
  static constexpr int max_delay = 7;
  static constexpr int max_stop_frames = 30;
  /// Frames at rest in a row off the mean (near_mean) after which the mean starts again.
  static constexpr int max_outliers = 3;
  /// While driving, at most one frame in this many is a view of the focal lengths (refit_focal).
  static constexpr int driving_view_frames = 15;
  /// Pose fits of a focal search per frame: a search (about 27 fits) spreads over 7 frames.
  static constexpr int focal_fits_per_frame = 4;

  /// Parks at `goal`, a pose in the layout's frame.
  Parking(const ParkingConfig<S, N>& config, const Pose2<S>& goal)
      : config_(config),
        estimator_(config.layout, config.mount, config.camera, config.pose),
        filter_(config.robot, config.filter),
        law_(config.robot, config.mount, config.camera, config.layout, goal, config.law) {
    if (estimator_.configuration_problem() != Status::ok)
      problem_ = estimator_.configuration_problem();
    else if (filter_.configuration_problem() != Status::ok)
      problem_ = filter_.configuration_problem();
    else if (law_.configuration_problem() != Status::ok)
      problem_ = law_.configuration_problem();
    else if (config.command_delay_frames < 0 || config.command_delay_frames > max_delay ||
             config.stop_frames < 0 || config.stop_frames > max_stop_frames ||
             config.max_rest_frames < 1 || !(config.min_flip_margin >= S(0)) ||
             !std::isfinite(config.min_flip_margin) || !(config.focal_sigma >= S(0)) ||
             !std::isfinite(config.focal_sigma))
      problem_ = Status::invalid_configuration;
    sent_.fill(WheelSpeeds<S>::Zero());
    focal_ = focal_before_rest_ = initial_focal();
  }

  /// Teaches by showing: parks where the robot sees `desired_pixels`, the goal being the pose
  /// goal_from_pixels() gives them, again each time the focal lengths are re-estimated.
  /// configuration_problem() is the status of that estimate when it fails.
  Parking(const ParkingConfig<S, N>& config, const Features<S, N>& desired_pixels)
      : Parking(config, goal_from_pixels(config, desired_pixels), desired_pixels) {}

  /// Teach by showing: the goal is where the pose estimate of the desired image puts the robot,
  /// so that the same model judges the goal and the current pose and calibration errors of the
  /// model cancel at the goal.
  static pose::PlanarPoseEstimate<S> goal_from_pixels(const ParkingConfig<S, N>& config,
                                                      const Features<S, N>& desired_pixels) {
    return pose::PlanarPoseEstimator<S, N>(config.layout, config.mount, config.camera, config.pose)
        .estimate(desired_pixels);
  }

  Status configuration_problem() const { return problem_; }

  /// One frame: `pixels` of the N dots in the layout's order, or nullptr when the frame has none.
  ParkingStep<S, N> step(const Features<S, N>* pixels) {
    ParkingStep<S, N> out;
    if (problem_ != Status::ok) {
      out.park.command = {WheelSpeeds<S>::Zero(), problem_, false};
      return out;
    }
    // The wheels followed, over the last period, the command sent delay + 1 periods ago; they
    // are at rest once that and the stop_frames before it were zero.
    const int delay = config_.command_delay_frames;
    filter_.predict(sent_[index(k_ - 1 - delay)], config_.law.period);
    const bool at_rest = zeros_sent_ > delay + config_.stop_frames;
    if (!at_rest) rest_frames_ = outliers_ = 0;
    // The first frame at rest: what driving left is the prior, kept before a new focal length
    // restarts the estimate.
    if (at_rest && rest_frames_ == 0 && pixels && pixels->allFinite()) {
      driven_ = filter_.started();
      driven_pose_ = filter_.pose();
      driven_covariance_ = filter_.covariance();
    }
    if (advance_focal_search()) filter_.reset();  // the estimate restarts with the new focal
    if (pixels && at_rest) {
      step_at_rest(*pixels, out);
    } else if (pixels) {
      out.measurement = filter_.started() ? estimator_.estimate(*pixels, filter_.pose())
                                          : estimator_.estimate(*pixels);
      if (!out.measurement.ok() && filter_.started())
        out.measurement = estimator_.estimate(*pixels);
      if (filter_.starts_afresh() && flip_is_likely(*pixels, out.measurement))
        out.measurement.status = Status::ambiguous_pose;
      out.update = filter_.update(out.measurement);
      if (!pose::measurement_used(out.update) && out.measurement.ok() && !focal_search_.running() &&
          take_driving_view())
        start_focal_view(*pixels, 1, out.measurement.pose, ++view_count_);
    }
    coasting_ = pose::measurement_used(out.update) ? 0 : coasting_ + 1;
    out.belief = {filter_.pose(), filter_.covariance(), filter_.started(), coasting_};
    Features<S, N> predicted;
    S nearest = S(0);
    if (filter_.started()) predicted = estimator_.predicted_pixels(filter_.pose(), &nearest);
    PoseBelief<S> usable = out.belief;
    if (at_rest && awaiting_focal()) usable.started = false;  // wait for this rest's focal view
    out.park = law_.step(usable, pixels, nearest > S(0) ? &predicted : nullptr);
    sent(out.park.command.wheels);
    return out;
  }

  /// A period in which the caller stopped the wheels instead of calling step() (a servo loop
  /// that lost the dots): the filter coasts on what the wheels did, the command on record is zero
  /// and the next one starts from rest. The estimate, the mode and the passes are kept.
  void wheels_stopped() {
    if (problem_ != Status::ok) return;
    filter_.predict(sent_[index(k_ - 1 - config_.command_delay_frames)], config_.law.period);
    ++coasting_;
    law_.wheels_stopped();
    sent(WheelSpeeds<S>::Zero());
  }

  /// Forgets the estimate and the passes (a kidnapped robot, a new run); keeps the focal scale
  /// learned, a property of the camera.
  void reset() {
    filter_.reset();
    law_.reset();
    sent_.fill(WheelSpeeds<S>::Zero());
    coasting_ = rest_frames_ = outliers_ = 0;
    driven_ = false;
    zeros_sent_ = zeros_counted;
  }

  const pose::PlanarPoseEstimator<S, N>& estimator() const { return estimator_; }
  const pose::PoseFilter<S>& filter() const { return filter_; }
  const ParkLaw<S, N>& law() const { return law_; }
  /// The focal lengths in use are config.camera's times focal_scale().scale.
  const pose::FocalScale<S>& focal_scale() const { return focal_; }

 private:
  Parking(const ParkingConfig<S, N>& config, const pose::PlanarPoseEstimate<S>& goal,
          const Features<S, N>& desired_pixels)
      : Parking(config, goal.pose) {
    if (!goal.ok())
      problem_ = goal.status;
    else if (problem_ == Status::ok)
      desired_ = desired_pixels;
  }

  void sent(const WheelSpeeds<S>& wheels) {
    sent_[index(k_)] = wheels;
    ++k_;
    zeros_sent_ = wheels.isZero(S(0)) ? std::min(zeros_sent_ + 1, zeros_counted) : 0;
  }

  /// A frame at rest: a non-finite one, or a misdetection (near_mean), stays out of the mean;
  /// max_outliers of them in a row start a new mean, the view having changed.
  void step_at_rest(const Features<S, N>& pixels, ParkingStep<S, N>& out) {
    if (!pixels.allFinite()) {
      out.measurement.status = Status::non_finite_input;
      out.update = filter_.update(out.measurement);
      return;
    }
    if (rest_frames_ > 0 && !near_mean(pixels)) {
      if (++outliers_ < max_outliers) {
        out.update = filter_.update(out.measurement);
        return;
      }
      rest_frames_ = 0;
    }
    outliers_ = 0;
    rest_frames_ = std::min(rest_frames_ + 1, config_.max_rest_frames);
    if (rest_frames_ == 1) {
      rest_view_ = ++view_count_;
      rest_search_frames_ = 0;
    }
    mean_ = rest_frames_ == 1 ? pixels : mean_ + (pixels - mean_) / S(rest_frames_);
    out.measurement = at_rest_estimate();
    if (restarts_filter(out.measurement) && learn_focal_now())
      start_focal_view(mean_, rest_frames_, out.measurement.pose, rest_view_);
    if (restarts_filter(out.measurement)) filter_.reset();
    out.update = filter_.update(out.measurement);
  }

  /// The fit of the mean pixels at rest, or its flipped twin when
  /// that fits clearly better. When the two fit nearly alike: the one nearer the estimate that
  /// driving left, or ambiguous_pose if the robot has not driven on an estimate since it came to
  /// rest.
  pose::PlanarPoseEstimate<S> at_rest_estimate() const {
    // After the first frame at rest the filter holds the fit of the previous mean: it seeds this
    // one.
    auto m = rest_frames_ > 1 && filter_.started()
                 ? estimator_.estimate_mean(mean_, rest_frames_, filter_.pose())
                 : estimator_.estimate_mean(mean_, rest_frames_);
    if (!m.ok() && rest_frames_ > 1) m = estimator_.estimate_mean(mean_, rest_frames_);
    if (!m.ok()) return m;
    const auto f = estimator_.flipped(mean_, m, rest_frames_);
    if (!f) return m;
    const bool flip_better = f->rms < m.rms;
    const auto& best = flip_better ? *f : m;
    const auto& other = flip_better ? m : *f;
    if (estimator_.cost_margin(best, other, rest_frames_) >= config_.min_flip_margin) return best;
    if (!driven_) {
      auto ambiguous = best;
      ambiguous.status = Status::ambiguous_pose;
      return ambiguous;
    }
    return distance_to_driven(m) <= distance_to_driven(*f) ? m : *f;
  }

  /// An estimate at rest the filter restarts from (and the focal length is fitted from): a fit,
  /// or one that waits for its flipped twin to be told apart.
  static bool restarts_filter(const pose::PlanarPoseEstimate<S>& e) {
    return e.ok() || e.status == Status::ambiguous_pose;
  }

  /// Whether this frame driving is taken as a view of the focal lengths (then recorded as the
  /// last one): at most every driving_view_frames, until two views agree.
  bool take_driving_view() {
    if (config_.focal_sigma <= S(0) || focal_disabled_ || focal_learned_ ||
        k_ - last_driving_view_k_ < driving_view_frames)
      return false;
    last_driving_view_k_ = k_;
    return true;
  }

  /// At rest, once the mean holds twice the frames of this rest's last view (1, then about 8,
  /// 16, 32, … frames: a view waits for the search of the last one to end).
  bool learn_focal_now() const {
    return config_.focal_sigma > S(0) && !focal_disabled_ &&
           rest_frames_ >= std::max(1, 2 * rest_search_frames_);
  }

  /// Starts the focal search of a view (refit_focal's fit, spread over the next frames); nothing
  /// when one runs. A rest's first view has the belief before it as its prior, and its later
  /// views the belief before this rest, so that each rest's frames count once.
  void start_focal_view(const Features<S, N>& pixels, int frames, const Pose2<S>& near, long view) {
    if (focal_search_.running()) return;
    const bool driving = view != rest_view_;
    if (driving || rest_search_frames_ == 0) focal_before_rest_ = focal_;
    if (!focal_search_.start(estimator_.with_camera(config_.camera), pixels, frames, near,
                             focal_before_rest_))
      return;
    search_first_of_rest_ = !driving && rest_search_frames_ == 0;
    if (!driving) rest_search_frames_ = frames;
    search_view_ = view;
    search_driving_ = driving;
    search_prior_ = focal_before_rest_;
  }

  /// Whether the search of this rest's first view runs while the focal lengths are not yet
  /// learned.
  bool awaiting_focal() const {
    return focal_search_.running() && search_first_of_rest_ && search_view_ == rest_view_ &&
           !focal_learned_ && !focal_disabled_;
  }

  /// focal_fits_per_frame more fits of a running search; true when its end changed the focal
  /// lengths in use.
  bool advance_focal_search() {
    if (!focal_search_.running()) return false;
    const auto fit = focal_search_.advance(focal_fits_per_frame);
    return fit && !focal_disabled_ && refit_focal(*fit);
  }

  /// What a finished search's view says of the focal lengths: the mean of frames at rest, or a
  /// frame driving whose fit the filter rejected, which counts only when it puts the focal
  /// lengths in use over 3σ off. A view's evidence counts once its σ is under half the prior's.
  /// The first view's waits for a second view's to agree (within 3σ); then the two set the focal
  /// lengths of the estimator, of the law and of a taught goal, and each later view at rest
  /// refines them. A view that disagrees shows a model error that is not the focal length's (a
  /// principal point, a mount: research/full-pose.md), which a focal scale would only bend: the
  /// configured focal lengths are used again and no longer re-estimated. True when the focal
  /// lengths in use changed.
  bool refit_focal(const pose::FocalScaleFit<S>& fit) {
    const pose::FocalScale<S>& prior = search_prior_;
    if (fit.posterior.variance > prior.variance / S(4)) return false;
    const auto view_evidence = evidence(prior, fit.posterior);
    const S off = view_evidence.scale - focal_.scale;
    if (search_driving_ && off * off <= S(9) * view_evidence.variance) return false;
    if (!focal_learned_) {
      if (!first_view_ || first_view_id_ == search_view_) {
        first_view_ = view_evidence;
        first_view_id_ = search_view_;
        return false;
      }
      if (!agree(*first_view_, view_evidence)) {
        focal_disabled_ = true;
        return false;
      }
      focal_learned_ = true;
      const auto before = fuse(prior, *first_view_);
      if (search_view_ == rest_view_) focal_before_rest_ = before;
      return adopt(fuse(before, view_evidence));
    }
    if (!agree(prior, view_evidence)) {
      focal_disabled_ = true;
      return adopt(initial_focal());
    }
    return adopt(fit.posterior);
  }

  /// Uses `f` when it moves the focal lengths by over 0.1 % (true then); else keeps them and
  /// takes its variance.
  bool adopt(const pose::FocalScale<S>& f) {
    if (std::abs(f.scale - focal_.scale) > S(1e-3) * focal_.scale) return use_focal(f);
    focal_.variance = f.variance;
    return false;
  }

  /// What a view alone says: the posterior divided by the prior (Gaussians, in information form).
  static pose::FocalScale<S> evidence(const pose::FocalScale<S>& prior,
                                      const pose::FocalScale<S>& posterior) {
    const S information = S(1) / posterior.variance - S(1) / prior.variance;
    return {(posterior.scale / posterior.variance - prior.scale / prior.variance) / information,
            S(1) / information};
  }

  static pose::FocalScale<S> fuse(const pose::FocalScale<S>& a, const pose::FocalScale<S>& b) {
    const S information = S(1) / a.variance + S(1) / b.variance;
    return {(a.scale / a.variance + b.scale / b.variance) / information, S(1) / information};
  }

  static bool agree(const pose::FocalScale<S>& a, const pose::FocalScale<S>& b) {
    return (a.scale - b.scale) * (a.scale - b.scale) <= S(9) * (a.variance + b.variance);
  }

  pose::FocalScale<S> initial_focal() const {
    return {S(1),
            std::max(config_.focal_sigma * config_.focal_sigma, std::numeric_limits<S>::min())};
  }

  /// The estimator, the goal of a taught image and the law with the focal lengths times
  /// f.scale. When the taught image does not fit with them (a model error too), nothing changes
  /// and the focal lengths are no longer re-estimated; false then.
  bool use_focal(const pose::FocalScale<S>& f) {
    const Intrinsics<S> camera = pose::scaled_focal(config_.camera, f.scale);
    const auto estimator = estimator_.with_camera(camera);
    Pose2<S> goal = law_.goal();
    bool fits = true;
    if (desired_) {
      const auto taught = estimator.estimate(*desired_, goal);
      fits = taught.ok();
      goal = taught.pose;
    }
    if (!fits || !law_.recalibrate(camera, goal)) {
      focal_disabled_ = true;
      return false;
    }
    estimator_ = estimator;
    focal_ = f;
    return true;
  }

  /// Whether every coordinate of a frame at rest is within max(2 px, 6σ) of the mean: a frame
  /// beyond is a misdetection, or the view changed (max_outliers of them in a row).
  bool near_mean(const Features<S, N>& pixels) const {
    const S gate = std::max(S(2), S(6) * config_.pose.pixel_sigma);
    return ((pixels - mean_).cwiseAbs().array() <= gate).all();
  }

  /// Mahalanobis² of an estimate's pose from the one driving left.
  S distance_to_driven(const pose::PlanarPoseEstimate<S>& e) const {
    return pose::mahalanobis_squared(e.pose, driven_pose_,
                                     Mat3<S>(driven_covariance_ + e.covariance));
  }

  /// Whether the flipped twin of one frame's fit `m` fits nearly as well (within
  /// min_flip_margin) or better.
  bool flip_is_likely(const Features<S, N>& pixels, const pose::PlanarPoseEstimate<S>& m) const {
    if (!m.ok()) return false;
    const auto f = estimator_.flipped(pixels, m);
    return f && estimator_.cost_margin(m, *f) < config_.min_flip_margin;
  }

  static std::size_t index(long k) {
    return static_cast<std::size_t>(((k % (max_delay + 1)) + (max_delay + 1)) % (max_delay + 1));
  }

  ParkingConfig<S, N> config_;
  pose::PlanarPoseEstimator<S, N> estimator_;
  pose::PoseFilter<S> filter_;
  ParkLaw<S, N> law_;
  Status problem_ = Status::ok;
  std::array<WheelSpeeds<S>, max_delay + 1> sent_{};
  long k_ = 0;
  int coasting_ = 0;
  static constexpr int zeros_counted = max_delay + max_stop_frames + 1;  ///< enough for at rest
  int zeros_sent_ = zeros_counted;  ///< zero commands in a row, the last included (at most that)
  int rest_frames_ = 0;             ///< frames in mean_
  int outliers_ = 0;                ///< frames at rest in a row kept out of the mean
  Features<S, N> mean_ = Features<S, N>::Zero();  ///< of the pixels seen at rest
  bool driven_ = false;  ///< the filter had an estimate when the robot came to rest
  Pose2<S> driven_pose_{};
  Mat3<S> driven_covariance_ = Mat3<S>::Zero();
  std::optional<Features<S, N>> desired_;    ///< the taught image, when the goal is taught
  pose::FocalScale<S> focal_{};              ///< of the focal lengths in use
  pose::FocalScale<S> focal_before_rest_{};  ///< the prior of this rest's estimate
  bool focal_learned_ = false;               ///< two views agreed: focal_ is their estimate
  bool focal_disabled_ = false;  ///< two views disagreed: the configured focal lengths stay
  std::optional<pose::FocalScale<S>> first_view_;  ///< its evidence, until a second view's
  long first_view_id_ = 0;                         ///< the view it was seen in
  long view_count_ = 0;           ///< views of the focal lengths: rests and driving frames
  long rest_view_ = 0;            ///< this rest's
  long last_driving_view_k_ = 0;  ///< k_ of the last driving frame taken as a view
  pose::FocalScaleSearch<S, N> focal_search_;
  long search_view_ = 0;               ///< the view the running (or last) search is of
  bool search_driving_ = false;        ///< a frame driving, not a mean at rest
  bool search_first_of_rest_ = false;  ///< the first view of its rest
  pose::FocalScale<S> search_prior_{};
  int rest_search_frames_ = 0;  ///< frames at rest in this rest's last view (0: none yet)
};

}  // namespace ibvs::park
