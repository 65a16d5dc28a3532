// Parking (park/parking.hpp) as a loop::ServoLaw: servo_step hands it the normalized features
// (eq 20-21), it steps the pose estimate, filter and law on their pixels (eq 45), and when the
// loop stops the wheels instead (no frame, lost dots, a refused step) the filter coasts on the
// stop. at_goal() is the law's own verdict on the estimated pose: parked.
#pragma once

#include "ibvs/camera.hpp"
#include "ibvs/park/parking.hpp"
#include "ibvs/status.hpp"
#include "ibvs/types.hpp"

namespace ibvs::loop {

template <class S, int N> class ParkingServoLaw {
 public:
  using Scalar = S;
  static constexpr int points = N;

  /// `config.camera` must be the intrinsics the loop's features were normalized with.
  ParkingServoLaw(const park::ParkingConfig<S, N>& config, const Pose2<S>& goal)
      : camera_(config.camera), parking_(config, goal) {}

  /// Taught by showing: the goal is where `desired_pixels` are seen (park::Parking).
  ParkingServoLaw(const park::ParkingConfig<S, N>& config, const Features<S, N>& desired_pixels)
      : camera_(config.camera), parking_(config, desired_pixels) {}

  Status configuration_problem() const { return parking_.configuration_problem(); }

  /// One frame with all N dots seen. Allocates nothing.
  Command<S> step(const Features<S, N>& s) {
    const Features<S, N> pixels = camera_.pixel_features(s);
    last_ = parking_.step(&pixels);
    return last_.command();
  }

  /// Called by servo_step when it sent the stop instead of a command.
  void reset() {
    parking_.wheels_stopped();
    last_.park.command = {WheelSpeeds<S>::Zero(), Status::ok, false};
  }

  /// Parked: the estimate has stayed within the law's tolerance for its hold time.
  bool at_goal() const { return last_.park.outcome == park::ParkOutcome::parked; }

  /// The last step(): measurement, filter update, belief, mode and outcome.
  const park::ParkingStep<S, N>& last() const { return last_; }
  const park::Parking<S, N>& parking() const { return parking_; }

 private:
  Intrinsics<S> camera_;
  park::Parking<S, N> parking_;
  park::ParkingStep<S, N> last_{};
};

}  // namespace ibvs::loop
