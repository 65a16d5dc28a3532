// 8-bit gray images: a non-owning view over any buffer (a V4L2 mmap buffer, a simulator frame)
// and a small owning image for tests and tools. Pixel (x, y) is at data[y·stride + x]; its centre
// has image coordinates (u, v) = (x, y), the ViSP convention the intrinsics (eq 45) assume.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ibvs::vision {

/// An axis-aligned pixel rectangle [x, x + width) × [y, y + height).
struct Rect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  bool empty() const { return width <= 0 || height <= 0; }
  int right() const { return x + width; }    ///< one past the last column
  int bottom() const { return y + height; }  ///< one past the last row

  /// The part of this rectangle inside `other` (empty when they do not overlap).
  Rect clipped_to(const Rect& other) const {
    const int x0 = std::max(x, other.x), y0 = std::max(y, other.y);
    const int x1 = std::min(right(), other.right()), y1 = std::min(bottom(), other.bottom());
    if (x1 <= x0 || y1 <= y0) return {x0, y0, 0, 0};
    return {x0, y0, x1 - x0, y1 - y0};
  }
};

/// A read-only view of 8-bit gray pixels. It owns nothing; the buffer must outlive it.
/// A view is valid when data is non-null, width, height > 0 and stride ≥ width.
class GrayImageView {
 public:
  GrayImageView() = default;
  GrayImageView(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride)
      : data_(data), width_(width), height_(height), stride_(stride) {}
  GrayImageView(const std::uint8_t* data, int width, int height)
      : GrayImageView(data, width, height, width) {}

  const std::uint8_t* data() const { return data_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride() const { return stride_; }  ///< bytes from one row to the next

  bool valid() const { return data_ != nullptr && width_ > 0 && height_ > 0 && stride_ >= width_; }
  Rect bounds() const { return {0, 0, width_, height_}; }

  const std::uint8_t* row(int y) const { return data_ + static_cast<std::ptrdiff_t>(y) * stride_; }
  std::uint8_t at(int x, int y) const { return row(y)[x]; }

 private:
  const std::uint8_t* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

/// A writable view (what the renderer draws into).
class MutableGrayImageView {
 public:
  MutableGrayImageView() = default;
  MutableGrayImageView(std::uint8_t* data, int width, int height, std::ptrdiff_t stride)
      : data_(data), width_(width), height_(height), stride_(stride) {}

  std::uint8_t* data() const { return data_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::ptrdiff_t stride() const { return stride_; }
  bool valid() const { return data_ != nullptr && width_ > 0 && height_ > 0 && stride_ >= width_; }
  std::uint8_t* row(int y) const { return data_ + static_cast<std::ptrdiff_t>(y) * stride_; }
  std::uint8_t& at(int x, int y) const { return row(y)[x]; }

  operator GrayImageView() const { return {data_, width_, height_, stride_}; }

 private:
  std::uint8_t* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

/// An owning gray image with contiguous rows (stride = width unless asked otherwise).
class GrayImage {
 public:
  GrayImage() = default;
  GrayImage(int width, int height, std::uint8_t fill = 0) { resize(width, height, fill); }

  /// Reallocates only when the size grows beyond what is held.
  void resize(int width, int height, std::uint8_t fill = 0, int stride = 0) {
    width_ = std::max(0, width);
    height_ = std::max(0, height);
    stride_ = std::max(stride, width_);
    pixels_.assign(static_cast<std::size_t>(stride_) * static_cast<std::size_t>(height_), fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int stride() const { return stride_; }
  bool empty() const { return width_ == 0 || height_ == 0; }

  std::uint8_t* data() { return pixels_.data(); }
  const std::uint8_t* data() const { return pixels_.data(); }
  std::uint8_t& at(int x, int y) { return pixels_[static_cast<std::size_t>(y) * stride_ + x]; }
  std::uint8_t at(int x, int y) const { return pixels_[static_cast<std::size_t>(y) * stride_ + x]; }

  GrayImageView view() const { return {pixels_.data(), width_, height_, stride_}; }
  MutableGrayImageView mutable_view() { return {pixels_.data(), width_, height_, stride_}; }

 private:
  int width_ = 0;
  int height_ = 0;
  int stride_ = 0;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace ibvs::vision
