// One camera frame as the rest of the loop sees it: 8-bit gray pixels the source owns.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>

namespace ibvs::hal {

/// A non-owning view of an 8-bit gray frame. Row y starts at data + y·stride; pixels in a row are
/// contiguous. The pixels belong to the frame source and stay valid until its next call.
struct GrayFrame {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;                ///< bytes from one row to the next, ≥ width
  std::chrono::nanoseconds timestamp{0};  ///< capture time, CLOCK_MONOTONIC when the driver says so
  std::uint32_t sequence = 0;               ///< the source's frame counter (gaps = dropped frames)

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }
  std::uint8_t at(int x, int y) const { return data[y * stride + x]; }
};

}  // namespace ibvs::hal
