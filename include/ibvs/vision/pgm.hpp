// Reading and writing 8-bit PGM frames (Netpbm P5 binary and P2 ASCII, maxval ≤ 255), for tests
// and the debugging tools. Not for the control path: it does I/O and allocates.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>

#include "ibvs/nodiscard.hpp"
#include "ibvs/vision/gray_image.hpp"

namespace ibvs::vision {

enum class IBVS_NODISCARD_ENUM PgmStatus : std::uint8_t {
  ok,
  cannot_open,        ///< the file could not be opened
  not_pgm,            ///< no P5/P2 magic number
  bad_header,         ///< width, height or maxval missing, non-positive, or over 16 Mpixel
  unsupported_depth,  ///< maxval > 255 (16-bit PGM)
  truncated,          ///< fewer pixels than the header announces
  write_failed,
};

constexpr const char* to_string(PgmStatus s) {
  switch (s) {
    case PgmStatus::ok: return "ok";
    case PgmStatus::cannot_open: return "cannot_open";
    case PgmStatus::not_pgm: return "not_pgm";
    case PgmStatus::bad_header: return "bad_header";
    case PgmStatus::unsupported_depth: return "unsupported_depth";
    case PgmStatus::truncated: return "truncated";
    case PgmStatus::write_failed: return "write_failed";
  }
  return "unknown";
}

namespace detail {
/// Skips white space and '#' comments, then reads a non-negative decimal integer (-1 on failure).
inline long read_pgm_number(std::istream& in) {
  int c = in.peek();
  while (c != EOF) {
    if (c == '#') {
      while (c != EOF && c != '\n') c = in.get();
    } else if (std::isspace(c)) {
      in.get();
    } else {
      break;
    }
    c = in.peek();
  }
  long value = 0;
  int digits = 0;
  while ((c = in.peek()) != EOF && std::isdigit(c)) {
    value = value * 10 + (in.get() - '0');
    if (value > 1000000) return -1;
    ++digits;
  }
  return digits > 0 ? value : -1;
}
}  // namespace detail

/// The largest image read_pgm accepts: 16 Mpixel (4096 × 4096).
inline constexpr std::int64_t max_pgm_pixels = 4096 * 4096;

/// Reads a P5 or P2 image; a maxval below 255 is rescaled to 0-255. Nothing is allocated for
/// pixels that are not there: they are read in chunks first, so a header that promises more
/// than the file holds costs only what the file holds.
inline PgmStatus read_pgm(std::istream& in, GrayImage& image) {
  char magic[2] = {0, 0};
  if (!in.read(magic, 2) || magic[0] != 'P' || (magic[1] != '5' && magic[1] != '2'))
    return PgmStatus::not_pgm;
  const long w = detail::read_pgm_number(in), h = detail::read_pgm_number(in),
             maxval = detail::read_pgm_number(in);
  // In 64 bits: long is 32 bits on the board, where 65535 × 65535 would wrap.
  if (w <= 0 || h <= 0 || maxval <= 0 || std::int64_t(w) * h > max_pgm_pixels)
    return PgmStatus::bad_header;
  if (maxval > 255) return PgmStatus::unsupported_depth;
  const long n = w * h;  // at most 2^24
  std::string pixels;
  if (magic[1] == '5') {
    in.get();  // the single white-space character after maxval
    constexpr long chunk = 1 << 16;
    while (long(pixels.size()) < n) {
      const long want = std::min(chunk, n - long(pixels.size()));
      const std::size_t at = pixels.size();
      pixels.resize(at + std::size_t(want));
      in.read(pixels.data() + at, want);
      if (in.gcount() != want) return PgmStatus::truncated;
    }
  } else {
    for (long i = 0; i < n; ++i) {
      const long v = detail::read_pgm_number(in);
      if (v < 0) return PgmStatus::truncated;
      pixels.push_back(static_cast<char>(v > maxval ? maxval : v));
    }
  }
  image.resize(static_cast<int>(w), static_cast<int>(h));
  for (long i = 0; i < n; ++i) {
    const long v = static_cast<std::uint8_t>(pixels[std::size_t(i)]);
    image.data()[i] =
        static_cast<std::uint8_t>(maxval == 255 ? v : (v * 255 + maxval / 2) / maxval);
  }
  return PgmStatus::ok;
}

inline PgmStatus read_pgm(const std::string& path, GrayImage& image) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return PgmStatus::cannot_open;
  return read_pgm(in, image);
}

/// Writes a binary P5 image, row by row (the view's stride may exceed its width).
inline PgmStatus write_pgm(std::ostream& out, const GrayImageView& image) {
  if (!image.valid()) return PgmStatus::bad_header;
  out << "P5\n" << image.width() << ' ' << image.height() << "\n255\n";
  for (int y = 0; y < image.height(); ++y)
    out.write(reinterpret_cast<const char*>(image.row(y)), image.width());
  return out ? PgmStatus::ok : PgmStatus::write_failed;
}

inline PgmStatus write_pgm(const std::string& path, const GrayImageView& image) {
  std::ofstream out(path, std::ios::binary);
  if (!out) return PgmStatus::cannot_open;
  return write_pgm(out, image);
}

}  // namespace ibvs::vision
