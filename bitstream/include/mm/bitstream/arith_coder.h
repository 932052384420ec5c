// The adaptive binary arithmetic coder of bitstream 2.0 (spec.md, arithmetic
// decoding): an LZMA-style byte-oriented range coder with 15-bit adaptive
// probabilities whose adaptation slows down as a context sees more bits (as
// AV1's does). The decoder is the normative part; it is inline here because
// the block-list decoder calls bit() once per coded bit.
//
// Like ByteReader, the decoder has a sticky error: after the first error every
// read returns 0 and leaves the state alone, so callers check ok() once, after
// a whole structure. Reads past the end of the data give zero bytes (the
// definition's rule); they are reported by finish(), which every payload ends
// with.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mm::bs {

inline constexpr int kArithProbBits = 15;
inline constexpr std::uint32_t kArithProbOne = 1u << kArithProbBits;
inline constexpr std::uint16_t kArithProbInit = 16384;
inline constexpr std::uint32_t kArithTop = 1u << 24;
inline constexpr int kArithMaxEgPrefix = 24;
inline constexpr int kArithEgPrefixContexts = 8;
// Count saturates here; it only selects the adaptation rate.
inline constexpr std::uint8_t kArithMaxCount = 32;
// The largest ue() value, (1 << (MAX_EG_PREFIX + 1)) - 2, and se() magnitude.
inline constexpr std::uint32_t kArithMaxUe = (1u << (kArithMaxEgPrefix + 1)) - 2;
inline constexpr std::int32_t kArithMaxSe = std::int32_t(kArithMaxUe) + 1;

struct ArithContext {
  std::uint16_t p = kArithProbInit;  // P(bit 0) in 1/32768, always in [1, 32767]
  std::uint8_t count = 0;
};

struct UnsignedContexts {
  ArithContext prefix[kArithEgPrefixContexts];  // exp-Golomb prefix bit k uses prefix[Min(k, 7)]
};

struct SignedContexts {
  ArithContext nonzero, sign;
  UnsignedContexts mag;
};

namespace arith_detail {

// Fast at first (1/8), slower once the context has seen 16 and 32 bits, so
// that a context learns its probability quickly and then holds it steadily.
inline int rate(const ArithContext& c) {
  return 3 + (c.count >= 16) + (c.count >= 32);
}

// Never reaches 0 or 32768: P + ((32768 - P) >> Rate) < 32768 for P < 32768,
// and P - (P >> Rate) >= 1 for P >= 1. So 0 < Bound < Range in the coder.
inline void update(ArithContext& c, int bit) {
  const int r = rate(c);
  if (bit == 0)
    c.p = std::uint16_t(c.p + ((kArithProbOne - c.p) >> r));
  else
    c.p = std::uint16_t(c.p - (c.p >> r));
  if (c.count < kArithMaxCount) ++c.count;
}

}  // namespace arith_detail

class ArithDecoder {
 public:
  // Reads the first five bytes (init); a failure shows in ok().
  ArithDecoder(const std::uint8_t* data, std::size_t size);

  bool ok() const { return !failed_; }
  const char* error() const { return message_; }
  // Pos: bytes read so far, counting the zero bytes read past the end.
  std::uint64_t position() const { return pos_; }

  int bit(ArithContext& c) {
    if (failed_) return 0;
    // (Range >> 15) * P < 2^17 * 2^15: no overflow, and < Range since P < 32768.
    const int b = decide((range_ >> kArithProbBits) * c.p);
    arith_detail::update(c, b);
    return b;
  }

  int bypass() {
    if (failed_) return 0;
    return decide((range_ >> kArithProbBits) * (kArithProbOne / 2));
  }

  // n <= 24 bypass bits, most significant first.
  std::uint32_t bits(int n) {
    std::uint32_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 1) | std::uint32_t(bypass());
    return v;
  }

  // Exp-Golomb order 0 with adaptive prefix bits and bypass suffix bits:
  // small values cost little, the suffix is close to uniform anyway.
  std::uint32_t ue(UnsignedContexts& c) {
    int n = 0;
    while (bit(c.prefix[n < kArithEgPrefixContexts - 1 ? n : kArithEgPrefixContexts - 1]) == 1) {
      if (++n > kArithMaxEgPrefix) {
        fail("arithmetic-coded value is too large");
        return 0;
      }
    }
    const std::uint32_t v = (1u << n) - 1 + bits(n);
    return failed_ ? 0 : v;
  }

  std::int32_t se(SignedContexts& c) {
    if (bit(c.nonzero) == 0) return 0;
    const int negative = bit(c.sign);
    const std::int32_t m = std::int32_t(ue(c.mag)) + 1;
    if (failed_) return 0;
    return negative ? -m : m;
  }

  // The end of a payload: the decoder must have read exactly its bytes.
  bool finish();

 private:
  std::uint32_t next_byte() {
    const std::uint32_t b = pos_ < size_ ? data_[pos_] : 0;
    ++pos_;
    return b;
  }

  // Code < Range < 2^24 here, so neither shift loses a bit.
  // The decision against `bound`, then renormalisation.
  int decide(std::uint32_t bound) {
    int b = 1;
    if (code_ < bound) {
      range_ = bound;
      b = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
    }
    normalise();
    return b;
  }

  void normalise() {
    while (range_ < kArithTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next_byte();
    }
  }

  void fail(const char* message);

  const std::uint8_t* data_;
  std::uint64_t size_;
  std::uint64_t pos_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint32_t code_ = 0;
  bool failed_ = false;
  // Not a std::string: the decoder allocates nothing, so it cannot throw.
  char message_[80] = {};
};

// The reference encoder (informative): LZMA's carry handling, which holds
// back the last byte written and any run of 0xFF after it until a carry can
// no longer reach them.
class ArithEncoder {
 public:
  void bit(ArithContext& c, int bit);
  void bypass(int bit);
  void bits(std::uint32_t v, int n);              // n <= 24, most significant first
  void ue(UnsignedContexts& c, std::uint32_t v);  // v <= kArithMaxUe
  void se(SignedContexts& c, std::int32_t v);     // |v| <= kArithMaxSe
  // Flushes Low and returns the payload; the encoder starts afresh.
  std::vector<std::uint8_t> finish();

  // -log2 of the probability the context gives the bit, for rate estimates.
  static double bit_cost(const ArithContext& c, int bit);
  // Bits written so far, the fraction in Range included (for rate measures).
  double bits() const { return 8.0 * double(out_.size() + cache_size_) - std::log2(double(range_)); }

 private:
  void encode(std::uint32_t bound, int bit);
  void shift_low();

  std::uint64_t low_ = 0;  // below 2^33: bit 32 is a carry not yet propagated
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  std::vector<std::uint8_t> out_;
};

}  // namespace mm::bs
