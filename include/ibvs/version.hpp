// Library version; CMake reads it from here, so this is the one place it is written.
#pragma once

#define IBVS_VERSION_MAJOR 0
#define IBVS_VERSION_MINOR 1
#define IBVS_VERSION_PATCH 0

namespace ibvs {
inline constexpr int version_major = IBVS_VERSION_MAJOR;
inline constexpr int version_minor = IBVS_VERSION_MINOR;
inline constexpr int version_patch = IBVS_VERSION_PATCH;
}  // namespace ibvs
