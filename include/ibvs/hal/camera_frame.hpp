// One camera frame as the rest of the loop sees it: a view of 8-bit gray pixels that the source
// owns, with the driver's capture time and frame counter.
#pragma once

#include <chrono>
#include <cstdint>

#include "ibvs/vision/gray_image.hpp"

namespace ibvs::hal {

/// The pixels belong to the frame source and stay valid until its next call.
struct CameraFrame {
  vision::GrayImageView image;            ///< row y starts at image.row(y)
  std::chrono::nanoseconds timestamp{0};  ///< capture time, CLOCK_MONOTONIC when the driver says so
  std::uint32_t sequence = 0;             ///< the source's frame counter (gaps = dropped frames)
};

}  // namespace ibvs::hal
