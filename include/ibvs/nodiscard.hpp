// IBVS_NODISCARD_ENUM marks an enumeration of outcomes [[nodiscard]]: a call whose status is
// dropped does not compile (the presets build with warnings as errors). It is a macro only
// because clang-format 14 breaks the layout of `enum class IBVS_NODISCARD_ENUM E : T {`.
#pragma once

#define IBVS_NODISCARD_ENUM [[nodiscard]]
