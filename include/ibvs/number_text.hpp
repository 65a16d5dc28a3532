// Numbers from text, for the programs' command lines and configuration files (not the control
// path): the whole word must be the number, finite, and within the range asked for. One parser
// for every program, so that "12abc", "1e999" or an integer that wraps is always refused.
#pragma once

#include <charconv>
#include <cmath>
#include <limits>
#include <string_view>
#include <system_error>

namespace ibvs {

/// A finite real number that is all of `text`; "inf" only if `allow_infinity`.
[[nodiscard]] inline bool parse_real(std::string_view text, double& out,
                                     bool allow_infinity = false) {
  if (allow_infinity && text == "inf") {
    out = std::numeric_limits<double>::infinity();
    return true;
  }
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

/// An integer that is all of `text`, within [lo, hi].
[[nodiscard]] inline bool parse_integer(std::string_view text, long long lo, long long hi,
                                        long long& out) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi) return false;
  out = v;
  return true;
}

}  // namespace ibvs
