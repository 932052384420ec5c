// The arithmetic coder of bitstream 2.0 (mm/bitstream/arith_coder.h): known
// answers, round trips that must read back exactly the encoder's bytes, every
// error with its reference message, and the probability bounds the coder's
// 0 < Bound < Range rests on.
#include "mm/bitstream/arith_coder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace {

using mm::bs::ArithContext;
using mm::bs::ArithDecoder;
using mm::bs::ArithEncoder;
using mm::bs::SignedContexts;
using mm::bs::UnsignedContexts;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint32_t kMaxUe = (1u << 25) - 2;
constexpr std::int32_t kMaxSe = (1 << 25) - 1;

// A symbol program: what to code, with which context, and the value.
enum class Kind { bit, bypass, bits, ue, se };
struct Symbol {
  Kind kind;
  int arg;  // the context index (bit, ue, se) or the bit count (bits)
  std::int64_t value;
};

constexpr int kContexts = 4;
struct Contexts {
  ArithContext bit[kContexts];
  UnsignedContexts ue[kContexts];
  SignedContexts se[kContexts];
};

Bytes encode(const std::vector<Symbol>& program) {
  ArithEncoder e;
  Contexts c;
  for (const Symbol& s : program) {
    switch (s.kind) {
      case Kind::bit: e.bit(c.bit[s.arg], int(s.value)); break;
      case Kind::bypass: e.bypass(int(s.value)); break;
      case Kind::bits: e.bits(std::uint32_t(s.value), s.arg); break;
      case Kind::ue: e.ue(c.ue[s.arg], std::uint32_t(s.value)); break;
      case Kind::se: e.se(c.se[s.arg], std::int32_t(s.value)); break;
    }
  }
  return e.finish();
}

std::int64_t decode_one(ArithDecoder& d, Contexts& c, const Symbol& s) {
  switch (s.kind) {
    case Kind::bit: return d.bit(c.bit[s.arg]);
    case Kind::bypass: return d.bypass();
    case Kind::bits: return d.bits(s.arg);
    case Kind::ue: return d.ue(c.ue[s.arg]);
    case Kind::se: return d.se(c.se[s.arg]);
  }
  return -1;
}

// Decodes the program's symbols from the bytes and expects its values, then
// a clean end: finish() and exactly the bytes given read.
void expect_decodes(const Bytes& data, const std::vector<Symbol>& program) {
  ArithDecoder d(data.data(), data.size());
  ASSERT_TRUE(d.ok()) << d.error();
  Contexts c;
  for (std::size_t i = 0; i < program.size(); ++i)
    ASSERT_EQ(decode_one(d, c, program[i]), program[i].value) << "symbol " << i;
  EXPECT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d.position(), data.size());
  EXPECT_TRUE(d.finish()) << d.error();
  EXPECT_STREQ(d.error(), "");
}

void expect_round_trip(const std::vector<Symbol>& program) {
  expect_decodes(encode(program), program);
}

// The program of the mixed known-answer vector; the same one, with the same
// bytes, is in conformance/second_decoder/test_mmdec_arith.py, where the
// Python decoder (mmdec_arith.py) decodes it and a Python port of the
// definition's encoder writes the same bytes.
std::vector<Symbol> mixed_program() {
  std::vector<Symbol> p = {{Kind::bit, 0, 1},     {Kind::bit, 0, 0},  {Kind::bit, 0, 0}, {Kind::bypass, 0, 1},
                           {Kind::bits, 6, 0x2D}, {Kind::ue, 0, 0},   {Kind::ue, 0, 5},  {Kind::se, 0, -3},
                           {Kind::se, 0, 0},      {Kind::se, 0, 1000}};
  for (int i = 0; i < 40; ++i) p.push_back({Kind::bit, 0, 0});
  p.push_back({Kind::bit, 0, 1});
  p.push_back({Kind::ue, 0, kMaxUe});
  p.push_back({Kind::se, 0, -kMaxSe});
  return p;
}
const Bytes kMixedBytes = {0x00, 0x98, 0x4f, 0x9b, 0xcf, 0x54, 0x3f, 0x91, 0xc3, 0xee, 0x76,
                           0xf2, 0xdf, 0xff, 0xfd, 0xcc, 0x1d, 0xa9, 0xda, 0x30, 0x00, 0x00};

// '0'/'1' a bit of context 0, 'p'/'q' a bypass 0/1.
std::vector<Symbol> program_from(const std::string& s) {
  std::vector<Symbol> p;
  for (char ch : s) {
    if (ch == '0' || ch == '1')
      p.push_back({Kind::bit, 0, ch - '0'});
    else
      p.push_back({Kind::bypass, 0, ch == 'q'});
  }
  return p;
}

TEST(ArithKnownAnswer, EmptyAndOneBitByHand) {
  // Nothing coded: Low = 0 flushed behind the initial cache byte 0.
  EXPECT_EQ(encode({}), Bytes(5, 0));
  expect_round_trip({});
  // One 1 bit at P = 16384: Bound = (0xFFFFFFFF >> 15) * 16384 = 0x7FFFC000
  // becomes Low. The first shift writes the cache byte 00 and keeps 7F; the
  // second sees FF (0xFFC00000 >= 0xFF000000) and holds it back; the third
  // writes 7F FF and keeps C0; the last two write C0 and 00.
  const Bytes one = {0x00, 0x7F, 0xFF, 0xC0, 0x00};
  EXPECT_EQ(encode({{Kind::bit, 0, 1}}), one);
  expect_decodes(one, {{Kind::bit, 0, 1}});
}

TEST(ArithKnownAnswer, MixedProgram) {
  EXPECT_EQ(encode(mixed_program()), kMixedBytes);
  expect_decodes(kMixedBytes, mixed_program());
}

TEST(ArithKnownAnswer, CarryThroughAHeldBackFF) {
  // The carry reaches the cache byte 08 through one held-back FF: 09 00.
  const auto program = program_from("00000000qq010000000q00000p000000p00000q000q00q0q00p000q000p0");
  const Bytes expected = {0x00, 0x09, 0x00, 0x6d, 0xca, 0x40, 0x00, 0x00};
  EXPECT_EQ(encode(program), expected);
  expect_decodes(expected, program);
}

TEST(ArithRoundTrip, LongRandomBitsCostWhatTheContextsEstimate) {
  for (double p1 : {0.5, 0.2, 0.05, 0.001, 0.9999}) {
    std::mt19937_64 rng(std::uint64_t(p1 * 1e6));
    std::bernoulli_distribution one(p1);
    std::vector<Symbol> program;
    for (int i = 0; i < 200000; ++i) program.push_back({Kind::bit, i % kContexts, one(rng)});
    const Bytes data = encode(program);
    expect_decodes(data, program);
    // The coder loses little against the adaptive model's own estimate.
    Contexts c;
    double cost = 0;
    for (const Symbol& s : program) {
      cost += ArithEncoder::bit_cost(c.bit[s.arg], int(s.value));
      mm::bs::arith_detail::update(c.bit[s.arg], int(s.value));
    }
    EXPECT_LE(double(data.size()) * 8, cost * 1.01 + 64) << "P(1) = " << p1;
    EXPECT_GE(double(data.size()) * 8, cost * 0.99) << "P(1) = " << p1;
  }
}

TEST(ArithRoundTrip, RandomMixedPrograms) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Symbol> program;
    const double p1 = std::uniform_real_distribution<double>(0, 1)(rng);
    for (int i = 0; i < 5000; ++i) {
      const int arg = int(rng() % kContexts);
      switch (rng() % 5) {
        case 0:
          program.push_back({Kind::bit, arg, std::uniform_real_distribution<double>(0, 1)(rng) < p1});
          break;
        case 1: program.push_back({Kind::bypass, 0, std::int64_t(rng() & 1)}); break;
        case 2: {
          const int n = int(rng() % 25);
          program.push_back({Kind::bits, n, std::int64_t(rng() & ((1u << n) - 1))});
          break;
        }
        case 3:
          program.push_back({Kind::ue, arg, std::int64_t((rng() >> (rng() % 64)) % (kMaxUe + 1))});
          break;
        default: {
          const std::int64_t m = std::int64_t((rng() >> (rng() % 64)) % std::uint64_t(kMaxSe + 1));
          program.push_back({Kind::se, arg, rng() & 1 ? -m : m});
        }
      }
    }
    expect_round_trip(program);
  }
}

TEST(ArithRoundTrip, UeAndSeExtremes) {
  std::vector<Symbol> program;
  for (std::uint32_t v : {0u, 1u, 2u, 3u, 6u, 7u, (1u << 24) - 2, (1u << 24) - 1, kMaxUe - 1, kMaxUe, 0u})
    program.push_back({Kind::ue, 1, v});
  for (std::int32_t v : {0, 1, -1, 2, -2, 1000, -1000, (1 << 24) - 1, -(1 << 24), kMaxSe, -kMaxSe, 0})
    program.push_back({Kind::se, 2, v});
  expect_round_trip(program);
}

TEST(ArithRoundTrip, BypassAndBits) {
  std::mt19937_64 rng(3);
  std::vector<Symbol> program;
  for (int i = 0; i < 20000; ++i) {
    program.push_back({Kind::bypass, 0, std::int64_t(rng() & 1)});
    const int n = i % 25;
    program.push_back({Kind::bits, n, std::int64_t(rng() & ((1u << n) - 1))});
  }
  program.push_back({Kind::bits, 24, 0xFFFFFF});
  program.push_back({Kind::bits, 24, 0});
  const Bytes data = encode(program);
  expect_decodes(data, program);
  // Bypass bits cost one bit each, give or take the rounding of Bound.
  std::uint64_t bits = 0;
  for (const Symbol& s : program) bits += s.kind == Kind::bits ? std::uint64_t(s.arg) : 1;
  EXPECT_LE(data.size() * 8, bits + bits / 1000 + 64);
}

TEST(ArithRoundTrip, ExtremeProbabilitiesKeepBoundInsideRange) {
  // P at the ends of its range, at every rate: Bound is then as small as
  // 512, or Range - Bound is, and a bit can need two normalising shifts.
  for (std::uint16_t p : {std::uint16_t(1), std::uint16_t(32767)}) {
    for (std::uint8_t count : {std::uint8_t(0), std::uint8_t(16), std::uint8_t(32)}) {
      std::mt19937_64 rng(p + count);
      std::vector<int> bits(20000);
      for (int& b : bits) b = int(rng() & 1);
      ArithEncoder e;
      ArithContext ce{p, count};
      for (int b : bits) {
        e.bit(ce, b);
        ce = ArithContext{p, count};  // keep P at the edge
      }
      const Bytes data = e.finish();
      ArithDecoder d(data.data(), data.size());
      for (std::size_t i = 0; i < bits.size(); ++i) {
        ArithContext cd{p, count};
        ASSERT_EQ(d.bit(cd), bits[i]) << "P " << p << " count " << int(count) << " bit " << i;
      }
      EXPECT_TRUE(d.finish()) << d.error();
    }
  }
}

TEST(ArithProbability, StaysWithinBoundsOverLongRuns) {
  ArithEncoder e;
  ArithContext c;
  std::vector<Symbol> program;
  for (int b : {0, 1, 0}) {
    for (int i = 0; i < 100000; ++i) {
      e.bit(c, b);
      ASSERT_GE(c.p, 1);
      ASSERT_LE(c.p, 32767);
      program.push_back({Kind::bit, 0, b});
    }
    // The fixed points at rate 5: (32768 - P) >> 5 and P >> 5 reach 0.
    EXPECT_EQ(c.p, b == 0 ? 32737 : 31);
    EXPECT_EQ(c.count, 32);
  }
  const Bytes data = e.finish();
  ArithDecoder d(data.data(), data.size());
  ArithContext cd;
  for (const Symbol& s : program) {
    ASSERT_EQ(d.bit(cd), s.value);
    ASSERT_GE(cd.p, 1);
    ASSERT_LE(cd.p, 32767);
  }
  EXPECT_EQ(cd.p, c.p);
  EXPECT_TRUE(d.finish()) << d.error();
}

TEST(ArithProbability, AdaptationRateFollowsCount) {
  ArithContext c;
  ArithEncoder e;
  e.bit(c, 0);  // rate 3
  EXPECT_EQ(c.p, 16384 + (16384 >> 3));
  c = ArithContext{16384, 16};
  e.bit(c, 1);  // rate 4
  EXPECT_EQ(c.p, 16384 - (16384 >> 4));
  EXPECT_EQ(c.count, 17);
  c = ArithContext{16384, 32};
  e.bit(c, 1);  // rate 5; Count stays
  EXPECT_EQ(c.p, 16384 - (16384 >> 5));
  EXPECT_EQ(c.count, 32);
}

TEST(ArithCost, IsMinusLog2OfTheProbability) {
  EXPECT_DOUBLE_EQ(ArithEncoder::bit_cost(ArithContext{}, 0), 1.0);
  EXPECT_DOUBLE_EQ(ArithEncoder::bit_cost(ArithContext{}, 1), 1.0);
  EXPECT_DOUBLE_EQ(ArithEncoder::bit_cost(ArithContext{8192, 0}, 0), 2.0);
  EXPECT_DOUBLE_EQ(ArithEncoder::bit_cost(ArithContext{8192, 0}, 1), std::log2(4.0 / 3.0));
}

TEST(ArithEncoder, StartsAfreshAfterFinish) {
  ArithEncoder e;
  ArithContext c;
  e.bit(c, 1);
  e.bypass(0);
  EXPECT_FALSE(e.finish().empty());
  c = ArithContext{};
  e.bit(c, 1);
  EXPECT_EQ(e.finish(), Bytes({0x00, 0x7F, 0xFF, 0xC0, 0x00}));
}

// Every read after an error gives 0 and reads nothing.
void expect_stuck(ArithDecoder& d, const std::string& message) {
  EXPECT_FALSE(d.ok());
  EXPECT_EQ(d.error(), message);
  const std::uint64_t pos = d.position();
  ArithContext c;
  UnsignedContexts u;
  SignedContexts s;
  EXPECT_EQ(d.bit(c), 0);
  EXPECT_EQ(d.bypass(), 0);
  EXPECT_EQ(d.bits(24), 0u);
  EXPECT_EQ(d.ue(u), 0u);
  EXPECT_EQ(d.se(s), 0);
  EXPECT_EQ(c.p, 16384) << "a context does not adapt after an error";
  EXPECT_EQ(d.position(), pos);
  EXPECT_FALSE(d.finish());
  EXPECT_EQ(d.error(), message) << "the first error is kept";
}

TEST(ArithErrors, FirstByteNotZero) {
  Bytes data = encode(mixed_program());
  data[0] = 1;
  ArithDecoder d(data.data(), data.size());
  expect_stuck(d, "arithmetic-coded data is corrupt");
}

TEST(ArithErrors, CodeNotBelowRange) {
  const Bytes data = {0x00, 0xFF, 0xFF, 0xFF, 0xFF};
  ArithDecoder d(data.data(), data.size());
  expect_stuck(d, "arithmetic-coded data is corrupt");
  // One less is a valid (if meaningless) start.
  const Bytes below = {0x00, 0xFF, 0xFF, 0xFF, 0xFE};
  ArithDecoder ok(below.data(), below.size());
  EXPECT_TRUE(ok.ok());
  EXPECT_TRUE(ok.finish()) << ok.error();
}

TEST(ArithErrors, ShorterThanFiveBytes) {
  for (std::size_t n = 0; n < 5; ++n) {
    const Bytes data(n, n == 1 ? 0x01 : 0x00);  // a bad first byte does not change the message
    ArithDecoder d(n ? data.data() : nullptr, n);
    expect_stuck(d, "arithmetic-coded data is truncated");
  }
}

TEST(ArithErrors, PayloadCutShort) {
  for (std::size_t cut = 1; cut <= 17; ++cut) {
    const Bytes data(kMixedBytes.begin(), kMixedBytes.end() - std::ptrdiff_t(cut));
    ArithDecoder d(data.data(), data.size());
    Contexts c;
    bool same = true;
    for (const Symbol& s : mixed_program()) same &= decode_one(d, c, s) == s.value;
    // Zero bytes stand in for the missing ones: the payload ends in 00 00,
    // so without them the symbols are the same, and only Pos tells.
    EXPECT_EQ(same, cut <= 2) << "cut " << cut;
    EXPECT_TRUE(d.ok()) << d.error();
    EXPECT_GT(d.position(), data.size());
    EXPECT_FALSE(d.finish());
    expect_stuck(d, "arithmetic-coded data is truncated");
  }
}

TEST(ArithErrors, TrailingBytes) {
  for (std::size_t extra : {1u, 3u, 1000u}) {
    Bytes data = kMixedBytes;
    data.resize(data.size() + extra, 0);
    ArithDecoder d(data.data(), data.size());
    Contexts c;
    for (const Symbol& s : mixed_program()) ASSERT_EQ(decode_one(d, c, s), s.value);
    EXPECT_FALSE(d.finish());
    expect_stuck(d, "arithmetic-coded data has " + std::to_string(extra) + " bytes after its end");
  }
}

TEST(ArithErrors, ExpGolombPrefixOf25Ones) {
  ArithEncoder e;
  UnsignedContexts ue;
  for (int k = 0; k < 25; ++k) e.bit(ue.prefix[k < 7 ? k : 7], 1);
  const Bytes data = e.finish();
  ArithDecoder d(data.data(), data.size());
  UnsignedContexts ud;
  EXPECT_EQ(d.ue(ud), 0u);
  expect_stuck(d, "arithmetic-coded value is too large");

  // The same inside se(): the value is 0, not a sign with a magnitude.
  ArithEncoder e2;
  SignedContexts se;
  e2.bit(se.nonzero, 1);
  e2.bit(se.sign, 1);
  for (int k = 0; k < 25; ++k) e2.bit(se.mag.prefix[k < 7 ? k : 7], 1);
  const Bytes data2 = e2.finish();
  ArithDecoder d2(data2.data(), data2.size());
  SignedContexts sd;
  EXPECT_EQ(d2.se(sd), 0);
  expect_stuck(d2, "arithmetic-coded value is too large");
}

}  // namespace
