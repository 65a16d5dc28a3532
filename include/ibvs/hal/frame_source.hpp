// The camera as the servo loop needs it: "give me the next frame within this time, or say why not".
#pragma once

#include <chrono>
#include <concepts>

#include "ibvs/hal/camera_frame.hpp"
#include "ibvs/hal/io_status.hpp"

namespace ibvs::hal {

/// A frame source waits at most `timeout` for the next frame. On IoStatus::ok, `frame` views
/// gray pixels valid until the next call; on any other status `frame` is unspecified and the
/// loop must stop the robot (timeout: the camera went silent; disconnected: it was unplugged).
/// Implementations: linux::V4l2Camera, and the simulator's camera.
template <class F>
concept FrameSource = requires(F& source, std::chrono::nanoseconds timeout, CameraFrame& frame) {
  { source.next_frame(timeout, frame) } -> std::same_as<IoStatus>;
};

}  // namespace ibvs::hal
