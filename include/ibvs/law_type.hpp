// Which law drives the robot: the paper's IBVS (ibvs_law.hpp), or parking at the goal pose
// (park/parking.hpp).
#pragma once

#include <cstdint>
#include <string_view>

namespace ibvs {

enum class LawType : std::uint8_t {
  ibvs,  ///< the paper's image-based law: stops where the image matches (eq 37)
  park,  ///< pose from the dots, fused with odometry, drives to the goal pose
};

constexpr const char* to_string(LawType l) { return l == LawType::park ? "park" : "ibvs"; }

/// "ibvs" or "park" into `out`; false (and `out` unchanged) for anything else.
[[nodiscard]] constexpr bool parse_law_type(std::string_view text, LawType& out) {
  if (text == "ibvs")
    out = LawType::ibvs;
  else if (text == "park")
    out = LawType::park;
  else
    return false;
  return true;
}

}  // namespace ibvs
