// The wheel-command protocol of docs/protocol.md: the bytes, the CRC, round trips over the whole
// value range, and a decoder that survives garbage, bit errors and truncation.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <ibvs/hal/protocol.hpp>

#include "allocation_counter.hpp"
#include "decoder_fuzz_body.hpp"
#include "test_support.hpp"

namespace ibvs::test {
namespace {

namespace p = hal::protocol;

std::vector<p::Frame> feed(p::Decoder& d, const std::uint8_t* bytes, std::size_t n) {
  std::vector<p::Frame> out;
  for (std::size_t i = 0; i < n; ++i) {
    p::Frame f;
    if (d.push(bytes[i], f)) out.push_back(f);
  }
  return out;
}
std::vector<p::Frame> feed(p::Decoder& d, const std::vector<std::uint8_t>& bytes) {
  return feed(d, bytes.data(), bytes.size());
}

p::FrameBytes bytes_of(const p::Frame& f) {
  p::FrameBytes b{};
  EXPECT_EQ(p::encode(f, b), p::FrameCheck::ok);
  return b;
}

p::Frame random_command(std::mt19937& rng) {
  std::uniform_int_distribution<int> speed(-p::max_raw_speed, p::max_raw_speed), byte(0, 255);
  return {p::FrameType::wheel_command, std::uint8_t(byte(rng)), 0, std::int16_t(speed(rng)),
          std::int16_t(speed(rng))};
}

TEST(Crc16, MatchesTheCcittFalseCheckValue) {
  const std::array<std::uint8_t, 9> check{'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(p::crc16(check), 0x29B1);
  EXPECT_EQ(p::crc16(std::span<const std::uint8_t>()), 0xFFFF);
  static_assert(p::crc16(std::array<std::uint8_t, 1>{0x00}) == 0xE1F0);
}

// protocol_core.h updates the CRC a byte at a time; docs/protocol.md gives the bit-at-a-time
// definition. They agree for every byte from every register value.
TEST(Crc16, ByteWiseUpdateEqualsTheBitWiseDefinition) {
  for (std::uint32_t crc = 0; crc <= 0xFFFF; crc += 0x0101) {
    for (std::uint32_t b = 0; b <= 0xFF; ++b) {
      std::uint16_t bitwise = std::uint16_t(crc ^ (b << 8));
      for (int i = 0; i < 8; ++i)
        bitwise = (bitwise & 0x8000) ? std::uint16_t((bitwise << 1) ^ 0x1021)
                                     : std::uint16_t(bitwise << 1);
      ASSERT_EQ(ibvs_wire_crc16_update(std::uint16_t(crc), std::uint8_t(b)), bitwise)
          << "crc " << crc << " byte " << b;
    }
  }
}

// Encoder and decoder are constexpr: a round trip at compile time.
constexpr bool round_trips_at_compile_time() {
  p::FrameBytes b{};
  const p::Frame f{p::FrameType::wheel_command, 200, 0, -32767, 32767};
  if (p::encode(f, b) != p::FrameCheck::ok) return false;
  p::Decoder d;
  p::Frame out;
  bool got = false;
  for (const std::uint8_t byte : b) got = d.push(byte, out);
  return got && out == f;
}
static_assert(round_trips_at_compile_time());

TEST(Protocol, FrameBytesAreTheOnesInTheDocs) {
  // docs/protocol.md, "Example": sequence 7, ω_r = +1.5 rad/s, ω_l = −0.25 rad/s.
  const p::FrameBytes b = bytes_of({p::FrameType::wheel_command, 7, 0, 1500, -250});
  const p::FrameBytes expected{0xA5, 0x5A, 0x01, 0x06, 0x07, 0x00,
                               0xDC, 0x05, 0x06, 0xFF, 0x00, 0x00};
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(b[i], expected[i]) << "byte " << i;
  const std::uint16_t crc = p::crc16(std::span<const std::uint8_t>(b.data() + 2, 8));
  EXPECT_EQ(b[10], crc & 0xFF);
  EXPECT_EQ(b[11], crc >> 8);
  EXPECT_EQ(crc, 0xA71E) << "update docs/protocol.md if the layout changed";
  EXPECT_EQ(b[10], 0x1E);
  EXPECT_EQ(b[11], 0xA7);
  // The stop frame and the telemetry frame of the docs (CRCs checked with Python's
  // binascii.crc_hqx(bytes, 0xFFFF), an independent CRC-16/CCITT-FALSE).
  p::FrameBytes stop{};
  p::encode_stop(8, stop);
  EXPECT_EQ(stop, (p::FrameBytes{0xA5, 0x5A, 0x01, 0x06, 0x08, 0x01, 0x00, 0x00, 0x00, 0x00, 0xDB,
                                 0x70}));
  const p::FrameBytes telemetry =
      bytes_of({p::FrameType::telemetry, 7, p::flag::watchdog_tripped, 1500, -250});
  EXPECT_EQ(telemetry, (p::FrameBytes{0xA5, 0x5A, 0x02, 0x06, 0x07, 0x02, 0xDC, 0x05, 0x06, 0xFF,
                                      0xE8, 0x2B}));
}

TEST(Protocol, EveryRawSpeedRoundTripsThroughTheDecoder) {
  p::Decoder d;
  std::size_t decoded = 0;
  for (int v = -p::max_raw_speed; v <= p::max_raw_speed; ++v) {
    const p::Frame f{p::FrameType(1 + (v & 1)), std::uint8_t(v & 0xFF), 0, std::int16_t(v),
                     std::int16_t(-v / 3)};
    const p::FrameBytes b = bytes_of(f);
    p::Frame out;
    bool got = false;
    for (const std::uint8_t byte : b) got = d.push(byte, out);
    ASSERT_TRUE(got) << v;
    ASSERT_EQ(out, f) << v;
    ++decoded;
  }
  EXPECT_EQ(decoded, 2u * p::max_raw_speed + 1u);
  EXPECT_EQ(d.stats().rejected(), 0u);
  EXPECT_EQ(d.stats().garbage_bytes, 0u);
}

template <class S> class ProtocolScalar : public ::testing::Test {};
TYPED_TEST_SUITE(ProtocolScalar, Scalars);

TYPED_TEST(ProtocolScalar, SpeedsRoundTripToTheNearestMilliradianOverTheWholeRange) {
  using S = TypeParam;
  for (int v = -p::max_raw_speed; v <= p::max_raw_speed; ++v) {
    const S speed = p::from_counts<S>(std::int16_t(v));
    std::int16_t raw = 0;
    ASSERT_TRUE(p::to_counts(speed, raw)) << v;
    ASSERT_EQ(raw, v);
  }
  EXPECT_TRUE(rc::check("a speed in range arrives rounded to 1 mrad/s", [] {
    const S r = S(*real(-32.767, 32.767)), l = S(*real(-32.767, 32.767));
    p::FrameBytes b{};
    RC_ASSERT(p::encode_wheel_command<S>(42, WheelSpeeds<S>(r, l), b) == p::FrameCheck::ok);
    p::Decoder d;
    p::Frame out;
    bool got = false;
    for (const std::uint8_t byte : b) got = d.push(byte, out);
    RC_ASSERT(got);
    // Half a count, plus the scalar's rounding of r * 1000 and of count / 1000 near 32.767.
    const double tolerance = 0.0005 + 4.0 * double(std::numeric_limits<S>::epsilon()) * 33.0;
    RC_ASSERT(std::abs(double(p::from_counts<S>(out.right)) - double(r)) <= tolerance);
    RC_ASSERT(std::abs(double(p::from_counts<S>(out.left)) - double(l)) <= tolerance);
    RC_ASSERT(out.sequence == 42);
  }));
}

TYPED_TEST(ProtocolScalar, EncoderRefusesWhatTheWireCannotCarry) {
  using S = TypeParam;
  const S bad[] = {std::numeric_limits<S>::quiet_NaN(),
                   std::numeric_limits<S>::infinity(),
                   -std::numeric_limits<S>::infinity(),
                   S(32.768),
                   S(-32.768),
                   S(1e6)};
  for (const S v : bad) {
    p::FrameBytes b{};
    b.fill(0xEE);
    EXPECT_EQ(p::encode_wheel_command<S>(1, WheelSpeeds<S>(v, S(0)), b),
              p::FrameCheck::out_of_range)
        << v;
    EXPECT_EQ(p::encode_wheel_command<S>(1, WheelSpeeds<S>(S(0), v), b),
              p::FrameCheck::out_of_range)
        << v;
    for (const std::uint8_t byte : b) EXPECT_EQ(byte, 0xEE);  // nothing written
  }
  std::int16_t raw = 0;
  EXPECT_TRUE(p::to_counts(S(32.767), raw));
  EXPECT_EQ(raw, 32767);
  EXPECT_TRUE(p::to_counts(S(-32.767), raw));
  EXPECT_EQ(raw, -32767);
}

TYPED_TEST(ProtocolScalar, EncodeAndDecodeAllocateNothing) {
  using S = TypeParam;
  p::Decoder d;
  std::size_t frames = 0, encoded = 0;
  std::size_t allocations = 0;
  {
    AllocationCounter counter;
    for (int i = 0; i < 1000; ++i) {
      p::FrameBytes b{};
      encoded += p::encode_wheel_command<S>(std::uint8_t(i),
                                            WheelSpeeds<S>(S(i) * S(0.01), -S(i) * S(0.02)),
                                            b) == p::FrameCheck::ok;
      b[3] = (i % 7 == 0) ? 0x09 : b[3];  // some bad frames on the way
      p::Frame f;
      for (const std::uint8_t byte : b) frames += d.push(byte, f) ? 1 : 0;
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(encoded, 1000u);        // up to ±19.98 rad/s: all within the protocol's range
  EXPECT_EQ(frames, 1000u - 143u);  // every 7th of 1000 (i = 0, 7, ..., 994) broken
  EXPECT_EQ(d.stats().bad_length, 143u);
}

TEST(Decoder, FindsEveryFrameBetweenRandomGarbage) {
  EXPECT_TRUE(rc::check("frames separated by garbage all come out, in order", [] {
    const auto count = *rc::gen::inRange(1, 20);
    const auto seed = *rc::gen::arbitrary<std::uint32_t>();
    std::mt19937 rng(seed);
    std::vector<std::uint8_t> stream;
    std::vector<p::Frame> sent;
    for (int i = 0; i < count; ++i) {
      const auto garbage = *rc::gen::container<std::vector<std::uint8_t>>(
          *rc::gen::inRange(0, 40), rc::gen::arbitrary<std::uint8_t>());
      stream.insert(stream.end(), garbage.begin(), garbage.end());
      const p::Frame f = random_command(rng);
      const p::FrameBytes b = bytes_of(f);
      stream.insert(stream.end(), b.begin(), b.end());
      sent.push_back(f);
    }
    p::Decoder d;
    const std::vector<p::Frame> got = feed(d, stream);
    // Garbage can by chance hold a start of frame that swallows the next frame only if it also
    // passes the CRC, which these seeds never do; everything sent must come out.
    RC_ASSERT(got.size() == sent.size());
    for (std::size_t i = 0; i < sent.size(); ++i) RC_ASSERT(got[i] == sent[i]);
  }));
}

TEST(Decoder, FindsAFrameRightAfterAFalseStartInsideGarbage) {
  // "A5 5A 01 06" looks like a header; the real frame starts inside what it would swallow.
  const p::Frame f{p::FrameType::wheel_command, 3, 0, 100, -100};
  const p::FrameBytes b = bytes_of(f);
  std::vector<std::uint8_t> stream{0xA5, 0x5A, 0x01, 0x06, 0x00, 0xA5};
  stream.insert(stream.end(), b.begin(), b.end());
  p::Decoder d;
  const auto got = feed(d, stream);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], f);
  EXPECT_EQ(d.stats().bad_crc, 1u);
}

TEST(Decoder, DetectsEverySingleBitErrorAndRecoversOnTheNextFrame) {
  std::mt19937 rng(5);
  std::size_t flips = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const p::Frame f = random_command(rng);
    const p::Frame next = random_command(rng);
    const p::FrameBytes good = bytes_of(f);
    const p::FrameBytes following = bytes_of(next);
    for (std::size_t bit = 0; bit < 8 * p::frame_size; ++bit) {
      p::FrameBytes bad = good;
      bad[bit / 8] = std::uint8_t(bad[bit / 8] ^ (1u << (bit % 8)));
      p::Decoder d;
      ASSERT_TRUE(feed(d, bad.data(), bad.size()).empty()) << "trial " << trial << " bit " << bit;
      const auto got = feed(d, following.data(), following.size());
      ASSERT_EQ(got.size(), 1u) << "trial " << trial << " bit " << bit;
      ASSERT_EQ(got[0], next);
      ++flips;
    }
  }
  EXPECT_EQ(flips, 200u * 96u);
}

TEST(Decoder, DetectsEveryDoubleBitErrorAndEveryBurstUpTo16Bits) {
  std::mt19937 rng(17);
  std::size_t patterns = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const p::FrameBytes good = bytes_of(random_command(rng));
    for (std::size_t i = 0; i < 8 * p::frame_size; ++i)
      for (std::size_t j = i + 1; j < 8 * p::frame_size; ++j) {
        p::FrameBytes bad = good;
        bad[i / 8] = std::uint8_t(bad[i / 8] ^ (1u << (i % 8)));
        bad[j / 8] = std::uint8_t(bad[j / 8] ^ (1u << (j % 8)));
        p::Decoder d;
        ASSERT_TRUE(feed(d, bad.data(), bad.size()).empty()) << "bits " << i << ", " << j;
        ++patterns;
      }
    // Bursts: first and last bit of the span flipped, bits between at random (bit k is bit
    // k % 8 of byte k / 8, counting in the order the UART sends them, LSB first).
    for (std::size_t start = 0; start < 8 * p::frame_size; ++start)
      for (std::size_t length = 3; length <= 16 && start + length <= 8 * p::frame_size; ++length)
        for (int k = 0; k < 4; ++k) {
          p::FrameBytes bad = good;
          for (std::size_t b = start; b < start + length; ++b)
            if (b == start || b == start + length - 1 || (rng() & 1))
              bad[b / 8] = std::uint8_t(bad[b / 8] ^ (1u << (b % 8)));
          p::Decoder d;
          ASSERT_TRUE(feed(d, bad.data(), bad.size()).empty())
              << "burst at " << start << " of " << length;
          ++patterns;
        }
  }
  EXPECT_GT(patterns, 10u * 4560u);
}

TEST(Decoder, RejectsEachKindOfBadFrameByName) {
  const p::FrameBytes good = bytes_of({p::FrameType::wheel_command, 1, 0, 10, 20});
  auto resealed = [](p::FrameBytes b) {  // a valid CRC over modified fields
    const std::uint16_t crc = p::crc16(std::span<const std::uint8_t>(b.data() + 2, 8));
    b[10] = std::uint8_t(crc & 0xFF);
    b[11] = std::uint8_t(crc >> 8);
    return b;
  };
  struct Case {
    p::FrameBytes bytes;
    p::FrameCheck why;
  };
  p::FrameBytes type = good, length = good, crc = good, minimum = good, reserved = good,
                stop_moving = good;
  type[2] = 0x03;
  length[3] = 0x07;
  crc[11] ^= 0x01;
  minimum[6] = 0x00;  // right = −32768
  minimum[7] = 0x80;
  reserved[5] = 0x80;
  stop_moving[5] = p::flag::stop;  // stop with ω_r = 10, ω_l = 20
  const Case cases[] = {{type, p::FrameCheck::unknown_type},
                        {length, p::FrameCheck::bad_length},
                        {crc, p::FrameCheck::bad_crc},
                        {resealed(minimum), p::FrameCheck::out_of_range},
                        {resealed(reserved), p::FrameCheck::bad_flags},
                        {resealed(stop_moving), p::FrameCheck::bad_flags}};
  for (const Case& c : cases) {
    p::Decoder d;
    EXPECT_TRUE(feed(d, c.bytes.data(), c.bytes.size()).empty()) << p::to_string(c.why);
    EXPECT_EQ(d.last_rejection(), c.why);
    EXPECT_EQ(d.stats().rejected(), 1u) << p::to_string(c.why);
    // And the next good frame still comes through.
    EXPECT_EQ(feed(d, good.data(), good.size()).size(), 1u) << p::to_string(c.why);
  }
}

TEST(Decoder, RefusesSpeedsBeyondTheReceiversLimit) {
  p::Decoder d(5000);  // motors good for 5 rad/s
  const p::FrameBytes ok = bytes_of({p::FrameType::wheel_command, 1, 0, 5000, -5000});
  const p::FrameBytes fast = bytes_of({p::FrameType::wheel_command, 2, 0, 5001, 0});
  const p::FrameBytes fast_back = bytes_of({p::FrameType::wheel_command, 3, 0, 0, -5001});
  EXPECT_EQ(feed(d, ok.data(), ok.size()).size(), 1u);
  EXPECT_TRUE(feed(d, fast.data(), fast.size()).empty());
  EXPECT_TRUE(feed(d, fast_back.data(), fast_back.size()).empty());
  EXPECT_EQ(d.stats().out_of_range, 2u);
  EXPECT_EQ(d.last_rejection(), p::FrameCheck::out_of_range);
}

TEST(Decoder, TruncatedFramesNeverDecodeAndDoNotHideTheNextFrame) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const p::FrameBytes cut = bytes_of(random_command(rng));
    const p::Frame next = random_command(rng);
    const p::FrameBytes whole = bytes_of(next);
    for (std::size_t keep = 1; keep < p::frame_size; ++keep) {
      p::Decoder d;
      ASSERT_TRUE(feed(d, cut.data(), keep).empty());
      EXPECT_EQ(d.pending(), keep) << "a frame's prefix is kept until it is proven wrong";
      const auto got = feed(d, whole.data(), whole.size());
      ASSERT_EQ(got.size(), 1u) << "trial " << trial << " keep " << keep;
      ASSERT_EQ(got[0], next);
    }
  }
}

TEST(Decoder, ResetDropsAPartialFrame) {
  const p::FrameBytes b = bytes_of({p::FrameType::telemetry, 9, p::flag::watchdog_tripped, -3, 4});
  p::Decoder d;
  EXPECT_TRUE(feed(d, b.data(), 6).empty());
  d.reset();
  EXPECT_EQ(d.pending(), 0u);
  EXPECT_TRUE(feed(d, b.data() + 6, 6).empty());
  const auto got = feed(d, b.data(), b.size());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].type, p::FrameType::telemetry);
  EXPECT_EQ(got[0].flags, p::flag::watchdog_tripped);
}

TEST(Decoder, FuzzPropertyHoldsOnRandomAndFrameRichInputs) {
  // The libFuzzer target's invariants on inputs made of garbage and damaged frames, so a
  // g++ build checks them too (scripts/fuzz runs the real fuzzer).
  std::mt19937 rng(2024);
  std::size_t frames = 0;
  for (int run = 0; run < 3000; ++run) {
    std::vector<std::uint8_t> input(1, std::uint8_t(rng()));
    const int pieces = int(rng() % 8);
    for (int k = 0; k < pieces; ++k) {
      if (rng() % 2) {
        p::FrameBytes b = bytes_of(random_command(rng));
        if (rng() % 3 == 0) b[rng() % p::frame_size] ^= std::uint8_t(1u << (rng() % 8));
        const long keep = rng() % 4 == 0 ? 1 + long(rng() % p::frame_size) : long(p::frame_size);
        input.insert(input.end(), b.begin(), b.begin() + keep);
      } else {
        for (int g = int(rng() % 20); g > 0; --g) input.push_back(std::uint8_t(rng()));
      }
    }
    frames += fuzz_decoder_once(input.data(), input.size());  // traps on a broken invariant
  }
  EXPECT_GT(frames, 1000u);  // the inputs did exercise the accepting path
}

}  // namespace
}  // namespace ibvs::test
