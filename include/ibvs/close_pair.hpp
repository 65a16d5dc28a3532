// Whether two of N image points are closer than a distance: the coincident-point test of
// check_features (feature_check.hpp). All pairs for few points, tested a vector of pairs at a
// time (SSE2, 32-bit ARM NEON for float), a spatial hash (O(N) expected) for many; every form
// gives the same answer for every input, the plain all-pairs loop's.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace ibvs {

/// N points as two coordinate arrays, x_i = xs[i], y_i = ys[i].
template <class S, int N> struct PointCoordinates {
  std::array<S, N> xs;
  std::array<S, N> ys;
};

/// Any i < j with (x_i − x_j)² + (y_i − y_j)² < min_separation², testing all N(N−1)/2 pairs
/// (no early exit: a branch-free loop that the compiler unrolls for small N).
template <class S, int N>
bool any_pair_closer_by_all_pairs(const PointCoordinates<S, N>& p, S min_separation) noexcept {
  const S min_d2 = min_separation * min_separation;
  bool closer = false;
  for (int i = 0; i < N; ++i)
    for (int j = i + 1; j < N; ++j) {
      const S dx = p.xs[i] - p.xs[j];
      const S dy = p.ys[i] - p.ys[j];
      closer |= dx * dx + dy * dy < min_d2;
    }
  return closer;
}

namespace detail {

/// 128-bit vectors of S for any_pair_closer_by_shifts: SSE2 (float and double) or 32-bit ARM's
/// NEON (float; it has no double lanes). Undefined where there is none: the plain loop is used.
/// None either where the compiler may fuse a multiply and an add (x86 FMA, ARM VFPv4 and AArch64:
/// GCC and clang contract by default): the plain loop's d² could then be rounded once where the
/// vector form rounds twice, or the other way, and the verdicts would differ. Nor where scalar
/// arithmetic is wider than its type (FLT_EVAL_METHOD ≠ 0: 32-bit x86 on the x87).
template <class S> struct PairLanes;

#if !defined(__FMA__) && !defined(__ARM_FEATURE_FMA) && (!defined(__FLT_EVAL_METHOD__) || __FLT_EVAL_METHOD__ == 0)
#if defined(__SSE2__)
template <> struct PairLanes<double> {
  using V = __m128d;
  using Mask = __m128d;
  static constexpr int size = 2;
  /// SSE2 keeps subnormals (unless the program sets flush-to-zero, for its scalar code too): any limit.
  static constexpr double smallest_limit = -std::numeric_limits<double>::infinity();
  static V load(const double* p) { return _mm_loadu_pd(p); }
  static V broadcast(double v) { return _mm_set1_pd(v); }
  /// Lanes r… of a, then the first lanes of b: (a_1, b_0) for r = 1.
  template <int r> static V rotate(V a, V b) {
    static_assert(r == 1);
    return _mm_shuffle_pd(a, b, 1);
  }
  /// All bits set in the lanes where (ax − bx)² + (ay − by)² < limit.
  static Mask closer(V ax, V ay, V bx, V by, V limit) {
    const V dx = _mm_sub_pd(ax, bx), dy = _mm_sub_pd(ay, by);
    return _mm_cmplt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), limit);
  }
  static Mask none() { return _mm_setzero_pd(); }
  static Mask either(Mask a, Mask b) { return _mm_or_pd(a, b); }
  static bool any(Mask m) { return _mm_movemask_pd(m) != 0; }
};

template <> struct PairLanes<float> {
  using V = __m128;
  using Mask = __m128;
  static constexpr int size = 4;
  /// SSE2 keeps subnormals (unless the program sets flush-to-zero, for its scalar code too): any limit.
  static constexpr float smallest_limit = -std::numeric_limits<float>::infinity();
  static V load(const float* p) { return _mm_loadu_ps(p); }
  static V broadcast(float v) { return _mm_set1_ps(v); }
  template <int r> static V rotate(V a, V b) {
    static_assert(r >= 1 && r <= 3);
    if constexpr (r == 2) return _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 3, 2));  // a2 a3 b0 b1
    const V edge = _mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 3, 3));                // a3 a3 b0 b0
    if constexpr (r == 1) return _mm_shuffle_ps(a, edge, _MM_SHUFFLE(2, 0, 2, 1));  // a1 a2 a3 b0
    else return _mm_shuffle_ps(edge, b, _MM_SHUFFLE(2, 1, 2, 0));                   // a3 b0 b1 b2
  }
  static Mask closer(V ax, V ay, V bx, V by, V limit) {
    const V dx = _mm_sub_ps(ax, bx), dy = _mm_sub_ps(ay, by);
    return _mm_cmplt_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), limit);
  }
  static Mask none() { return _mm_setzero_ps(); }
  static Mask either(Mask a, Mask b) { return _mm_or_ps(a, b); }
  static bool any(Mask m) { return _mm_movemask_ps(m) != 0; }
};
#elif defined(__ARM_NEON) && !defined(__aarch64__)
template <> struct PairLanes<float> {
  using V = float32x4_t;
  using Mask = uint32x4_t;
  static constexpr int size = 4;
  /// Below it a flushed subnormal (a product, a difference) could decide d² < min_d2: with
  /// min_d2 ≥ 2^−100 the flushed part is under half an ulp of any d² near it, and smaller d²
  /// compare true either way.
  static constexpr float smallest_limit = 0x1p-100f;
  static V load(const float* p) { return vld1q_f32(p); }
  static V broadcast(float v) { return vdupq_n_f32(v); }
  template <int r> static V rotate(V a, V b) { return vextq_f32(a, b, r); }
  static Mask closer(V ax, V ay, V bx, V by, V limit) {
    const V dx = vsubq_f32(ax, bx), dy = vsubq_f32(ay, by);
    return vcltq_f32(vaddq_f32(vmulq_f32(dx, dx), vmulq_f32(dy, dy)), limit);
  }
  static Mask none() { return vdupq_n_u32(0); }
  static Mask either(Mask a, Mask b) { return vorrq_u32(a, b); }
  static bool any(Mask m) {  // one NEON-to-core transfer, which stalls the Cortex-A8: the last step
    const uint32x2_t half = vorr_u32(vget_low_u32(m), vget_high_u32(m));
    return vget_lane_u32(vpmax_u32(half, half), 0) != 0;
  }
};
#endif
#endif  // no fused multiply-add, no wider scalar arithmetic

/// Whether PairLanes<S> exists and N points fill whole vectors of it.
template <class S, int N>
constexpr bool pairs_in_lanes = [] {
  if constexpr (requires { PairLanes<S>::size; }) return N >= 2 && N % PairLanes<S>::size == 0;
  else return false;
}();

}  // namespace detail

/// The all-pairs test a vector of pairs at a time, where PairLanes has vectors of S and N fills
/// them (the plain loop otherwise): point i against point i + k (mod N) for every i at once, for
/// k = 1 … N/2 (for k = N/2 only the first N/2 points, or all when N/2 points are not whole
/// vectors: a pair met twice changes nothing). The shifted points are the coordinate vectors
/// rotated across lanes, in registers. Each pair's d² is computed by the plain loop's operations
/// (the sign of dx, dy aside: exact in the default rounding to nearest), so the verdict is the
/// same for every input, non-finite ones included (a NaN d² compares false in both). 32-bit
/// NEON flushes subnormals to zero, which can move a d² across a min_separation² below 2^−100
/// (PairLanes::smallest_limit); those go to the plain loop.
template <class S, int N>
bool any_pair_closer_by_shifts(const PointCoordinates<S, N>& p, S min_separation) noexcept {
  const S min_d2 = min_separation * min_separation;
  if constexpr (detail::pairs_in_lanes<S, N>) {
    using Lanes = detail::PairLanes<S>;
    if (!(min_d2 < Lanes::smallest_limit)) {
      constexpr int W = Lanes::size, R = N / W;
      typename Lanes::V x[R], y[R];
      for (int j = 0; j < R; ++j) {
        x[j] = Lanes::load(&p.xs[W * j]);
        y[j] = Lanes::load(&p.ys[W * j]);
      }
      const typename Lanes::V limit = Lanes::broadcast(min_d2);
      typename Lanes::Mask closer = Lanes::none();
      // Registers [0, registers) against the points k further on: k = q·W + r lanes.
      const auto shift = [&]<int k>(std::integral_constant<int, k>, int registers) {
        constexpr int q = k / W, r = k % W;
        for (int j = 0; j < registers; ++j) {
          const int b = (j + q) % R, c = (b + 1) % R;
          if constexpr (r == 0) {
            closer = Lanes::either(closer, Lanes::closer(x[j], y[j], x[b], y[b], limit));
          } else {
            const typename Lanes::V bx = Lanes::template rotate<r>(x[b], x[c]);
            const typename Lanes::V by = Lanes::template rotate<r>(y[b], y[c]);
            closer = Lanes::either(closer, Lanes::closer(x[j], y[j], bx, by, limit));
          }
        }
      };
      [&]<int... k>(std::integer_sequence<int, k...>) {
        (shift(std::integral_constant<int, k + 1>{}, R), ...);
      }(std::make_integer_sequence<int, N / 2 - 1>{});
      shift(std::integral_constant<int, N / 2>{}, (N / 2) % W == 0 ? R / 2 : R);
      return Lanes::any(closer);
    }
  }
  return any_pair_closer_by_all_pairs<S, N>(p, min_separation);
}

namespace detail {

/// The smallest power of two ≥ v and its reciprocal, both exact, for a normal v whose power of
/// two has a normal reciprocal (the grid's v is within [2^−63, 2^111] for float, [2^−511, 2^996]
/// for double).
template <class S> std::array<S, 2> power_of_two_at_least(S v) noexcept {
  using Bits = std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t>;
  constexpr int mantissa_bits = std::numeric_limits<S>::digits - 1;
  constexpr Bits mantissa = (Bits(1) << mantissa_bits) - 1;
  constexpr Bits twice_bias = Bits(2 * (std::numeric_limits<S>::max_exponent - 1)) << mantissa_bits;
  const Bits up = (std::bit_cast<Bits>(v) + mantissa) & ~mantissa;  // a mantissa carries into the exponent
  return {std::bit_cast<S>(up), std::bit_cast<S>(twice_bias - up)};   // 2^e and 2^−e
}

}  // namespace detail

namespace detail {

/// any_pair_closer_by_grid for points known to be finite, with every |x_i|, |y_i| ≤ extent
/// (finite): each point goes into a square cell of a grid, found by hashing the cell's integer
/// coordinates into a table of 8·N heads (chains of the points in each bucket; 256 bytes at
/// N = 32, which GCC clears with a few vector stores, where 16·N took a `rep stos`), and is
/// compared only with the points in the 2×2 block of cells it can reach.
///
/// Why that block is enough: the cell side c is a power of two ≥ 2.5·|min_separation|, so two
/// points closer than that differ by less than 0.4 cell in x and in y (under 0.45 with the
/// rounding of the cell coordinate q = x/c + 2^17 + 1, exact but for that one addition; 2^28 for
/// double); the other point's cell is then this point's own or the one next to it on the side of
/// the half of the cell this point is in. Hash collisions only add pairs to compare, which are
/// tested exactly as in the all-pairs loop. c ≥ extent/2^17 (2^28) too, so that 2q stays in
/// [2, 2^19 + 2] (2^30 + 2), which a 32-bit integer holds.
///
/// min_separation² ≤ 0 or NaN is answered at once; one that is not a normal number goes to the
/// all-pairs loop.
template <class S, int N>
bool any_pair_closer_by_grid_of_finite(const PointCoordinates<S, N>& p, S min_separation, S extent) noexcept {
  static_assert(std::is_floating_point_v<S> && std::numeric_limits<S>::is_iec559);
  const S min_d2 = min_separation * min_separation;
  if (!(min_d2 > S(0))) return false;  // d² < min_d2 never holds
  if (!(min_d2 >= std::numeric_limits<S>::min() && min_d2 <= std::numeric_limits<S>::max()))
    return any_pair_closer_by_all_pairs<S, N>(p, min_separation);

  constexpr S half_range = sizeof(S) == sizeof(float) ? S(1 << 17) : S(1 << 28);
  // 1/c, c = the cell side (the power of two itself is not needed).
  const S per_cell =
      power_of_two_at_least<S>(std::max(S(2.5) * std::abs(min_separation), extent * (S(1) / half_range)))[1];

  // t = ⌊2q⌋: the cell is t/2, and t's low bit is the half of the cell the point is in. 2q is
  // 2x/c + 2·(half_range + 1) (x/c is exact: c is a power of two), so its one rounding is q's,
  // doubled. A loop of its own, so that it vectorizes.
  const S twice_per_cell = S(2) * per_cell;
  constexpr S twice_offset = S(2) * (half_range + S(1));
  std::array<std::int32_t, N> tx, ty;
  for (int i = 0; i < N; ++i) {
    tx[i] = static_cast<std::int32_t>(p.xs[i] * twice_per_cell + twice_offset);
    ty[i] = static_cast<std::int32_t>(p.ys[i] * twice_per_cell + twice_offset);
  }

  // The hash of a cell: the top bits of a 16-bit sum of products of its coordinates' low 16
  // bits (16-bit lanes multiply in one instruction on SSE2 and NEON).
  constexpr unsigned buckets = std::bit_ceil(unsigned(8 * N));
  static_assert(buckets <= 65536, "a 16-bit hash");
  constexpr int shift = 16 - std::countr_zero(buckets);
  // Odd multipliers, unsigned: a uint16_t operand is promoted to int, and 65535 · 0x9E37 would
  // overflow it; unsigned arithmetic wraps, and only the low 16 bits are kept.
  constexpr unsigned kx = 0x9E37u, ky = 0x85EBu;
  std::array<std::uint16_t, N> own, right_or_left, up_or_down, diagonal;
  for (int i = 0; i < N; ++i) {
    const auto cx = static_cast<std::uint16_t>(tx[i] >> 1);
    const auto cy = static_cast<std::uint16_t>(ty[i] >> 1);
    // The neighbour on the side of the half of the cell the point is in: c + 1 or c − 1.
    const auto nx = static_cast<std::uint16_t>(cx + 2 * (tx[i] & 1) - 1);
    const auto ny = static_cast<std::uint16_t>(cy + 2 * (ty[i] & 1) - 1);
    const auto hx = static_cast<std::uint16_t>(cx * kx), hnx = static_cast<std::uint16_t>(nx * kx);
    const auto hy = static_cast<std::uint16_t>(cy * ky), hny = static_cast<std::uint16_t>(ny * ky);
    own[i] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(hx + hy) >> shift);
    right_or_left[i] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(hnx + hy) >> shift);
    up_or_down[i] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(hx + hny) >> shift);
    diagonal[i] = static_cast<std::uint16_t>(static_cast<std::uint16_t>(hnx + hny) >> shift);
  }

  using Index = std::conditional_t<(N < 128), std::int8_t, std::int32_t>;
  std::array<Index, buckets> head;
  head.fill(Index(-1));
  std::array<Index, N> next;
  const auto closer_in = [&](unsigned bucket, int i) {
    for (int j = head[bucket]; j >= 0; j = next[j]) {
      const S dx = p.xs[j] - p.xs[i];
      const S dy = p.ys[j] - p.ys[i];
      if (dx * dx + dy * dy < min_d2) return true;
    }
    return false;
  };
  for (int i = 0; i < N; ++i) {
    // Against the points before it only: each pair is met once, from its later point.
    // Empty heads are −1 (all bits set): their AND is negative only when all four are empty.
    const int any = head[own[i]] & head[right_or_left[i]] & head[up_or_down[i]] & head[diagonal[i]];
    if (any >= 0 && (closer_in(own[i], i) || closer_in(right_or_left[i], i) ||
                             closer_in(up_or_down[i], i) || closer_in(diagonal[i], i)))
      return true;
    next[i] = head[own[i]];
    head[own[i]] = Index(i);
  }
  return false;
}

}  // namespace detail

/// The same answer as any_pair_closer_by_all_pairs, in O(N) expected time: a spatial hash of
/// the points (detail::any_pair_closer_by_grid_of_finite says how and why it is exact). Inputs
/// for which its argument does not hold (a non-finite coordinate, min_separation² not a normal
/// number) go to the all-pairs loop; for finite points, min_separation² ≤ 0 or NaN is answered
/// at once (false, as the all-pairs loop would).
template <class S, int N>
bool any_pair_closer_by_grid(const PointCoordinates<S, N>& p, S min_separation) noexcept {
  // Whether all coordinates are finite (x − x is NaN for ±∞ and NaN), and the largest.
  using Coordinates = Eigen::Array<S, N, 1>;
  const Eigen::Map<const Coordinates> x(p.xs.data()), y(p.ys.data());
  if (!((x - x).sum() + (y - y).sum() == S(0))) return any_pair_closer_by_all_pairs<S, N>(p, min_separation);
  const S extent = std::max(x.abs().maxCoeff(), y.abs().maxCoeff());
  return detail::any_pair_closer_by_grid_of_finite<S, N>(p, min_separation, extent);
}

/// The N from which any_pair_closer uses the grid: below it all pairs, a vector of them at a time
/// (any_pair_closer_by_shifts), are cheaper; four float lanes against two double ones move the
/// cross-over (measured on x86-64 in ibvs_bench_core, docs/performance.md).
template <class S> inline constexpr int kCloserPairGridFrom = sizeof(S) == sizeof(float) ? 32 : 16;

/// Any two of the points closer than min_separation (d² < min_separation²): all pairs below
/// kCloserPairGridFrom<S> points, the grid from there on. Same answer either way.
template <class S, int N>
bool any_pair_closer(const PointCoordinates<S, N>& p, S min_separation) noexcept {
  if constexpr (N >= kCloserPairGridFrom<S>) return any_pair_closer_by_grid<S, N>(p, min_separation);
  else return any_pair_closer_by_shifts<S, N>(p, min_separation);
}

namespace detail {

/// any_pair_closer for points known to be finite with every |x_i|, |y_i| ≤ extent (finite), as
/// check_features has them: the grid skips the finiteness and extent passes it would repeat.
template <class S, int N>
bool any_pair_closer_of_finite(const PointCoordinates<S, N>& p, S min_separation, S extent) noexcept {
  if constexpr (N >= kCloserPairGridFrom<S>) return any_pair_closer_by_grid_of_finite<S, N>(p, min_separation, extent);
  else return any_pair_closer_by_shifts<S, N>(p, min_separation);
}

}  // namespace detail

}  // namespace ibvs
