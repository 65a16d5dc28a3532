// The decoder's fuzz property, shared by the libFuzzer target (fuzz_decoder.cpp) and a GoogleTest
// that runs it on random inputs in every build: whatever the bytes, the decoder never reads or
// writes out of bounds (the sanitizers watch), holds at most one frame, and every frame it
// accepts is valid and is exactly the last 12 bytes it was fed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <ibvs/hal/protocol.hpp>

namespace ibvs::test {

/// Returns the number of frames decoded; calls __builtin_trap() on a broken invariant.
inline std::size_t fuzz_decoder_once(const std::uint8_t* data, std::size_t size) {
  namespace p = ibvs::hal::protocol;
  if (size == 0) return 0;
  // The first byte picks the receiver's speed limit, so that limit's checks are fuzzed too.
  const auto limit = static_cast<std::int16_t>((data[0] & 0x80) ? p::max_raw_speed : data[0] * 256);
  p::Decoder decoder(limit);
  std::size_t frames = 0;
  for (std::size_t i = 1; i < size; ++i) {
    p::Frame f;
    const bool got = decoder.push(data[i], f);
    if (decoder.pending() >= p::frame_size) __builtin_trap();
    if (!got) continue;
    ++frames;
    if (i + 1 < 1 + p::frame_size) __builtin_trap();  // a frame needs 12 bytes
    if (p::check_fields(f, limit) != p::FrameCheck::ok) __builtin_trap();
    p::FrameBytes again{};
    if (p::encode(f, again) != p::FrameCheck::ok) __builtin_trap();
    if (std::memcmp(again.data(), data + i + 1 - p::frame_size, p::frame_size) != 0)
      __builtin_trap();
    if (decoder.pending() != 0) __builtin_trap();
  }
  if (decoder.stats().frames != frames) __builtin_trap();

  // The other direction: the input read as a frame's fields either encodes to bytes a fresh
  // decoder gives back unchanged, or is refused by both.
  if (size >= 8) {
    p::Frame f{p::FrameType(data[1]), data[2], data[3],
               std::int16_t(std::uint16_t(data[4] | (data[5] << 8))),
               std::int16_t(std::uint16_t(data[6] | (data[7] << 8)))};
    p::FrameBytes bytes{};
    const p::FrameCheck c = p::encode(f, bytes);
    p::Decoder fresh;
    p::Frame out;
    bool decoded = false;
    for (const std::uint8_t b : bytes) decoded = fresh.push(b, out) || decoded;
    if ((c == p::FrameCheck::ok) != decoded) __builtin_trap();
    if (decoded && !(out == f)) __builtin_trap();
  }
  return frames;
}

}  // namespace ibvs::test
