// The scalar the programs run the servo loop in.
#pragma once

namespace ibvs {

/// float on 32-bit ARM, where NEON vectorizes float only (the BeagleBone Black's Cortex-A8),
/// double elsewhere.
#if defined(__arm__)
using LoopScalar = float;
#else
using LoopScalar = double;
#endif

}  // namespace ibvs
