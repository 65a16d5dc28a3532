// Numbers from text and back, for the programs' command lines, configuration files and messages
// (not the control path): the whole word must be the number, finite, and within the range asked
// for. One parser for every program, so that "12abc", "1e999" or an integer that wraps is always
// refused; one printer, so that a number written out reads back as the same double.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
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

/// The shortest of 15-17 significant digits that reads back as exactly `v`; "inf" or "-inf".
inline std::string real_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace ibvs
