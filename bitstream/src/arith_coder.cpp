#include "mm/bitstream/arith_coder.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <utility>

namespace mm::bs {

ArithDecoder::ArithDecoder(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
  // The first byte is the encoder's initial cache byte, which no carry can
  // reach (Low + Range starts below 2^32 and never grows): anything but 0
  // cannot come from an encoder.
  const std::uint32_t first = next_byte();
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
  // The shortest payload is five bytes; below that nothing was coded, so
  // that is the error even when the bytes present are also wrong.
  if (size < 5)
    fail("arithmetic-coded data is truncated");
  else if (first != 0 || code_ >= range_)
    fail("arithmetic-coded data is corrupt");
}

bool ArithDecoder::finish() {
  if (failed_) return false;
  if (pos_ > size_) {
    fail("arithmetic-coded data is truncated");
  } else if (pos_ < size_) {
    failed_ = true;
    std::snprintf(message_, sizeof message_, "arithmetic-coded data has %llu bytes after its end",
                  static_cast<unsigned long long>(size_ - pos_));
  }
  return ok();
}

void ArithDecoder::fail(const char* message) {
  if (failed_) return;
  failed_ = true;
  std::snprintf(message_, sizeof message_, "%s", message);
}

void ArithEncoder::encode(std::uint32_t bound, int bit) {
  if (bit == 0) {
    range_ = bound;
  } else {
    low_ += bound;
    range_ -= bound;
  }
  // One bit can leave Range as small as 2^9 (P = 1), so up to two shifts.
  while (range_ < kArithTop) {
    range_ <<= 8;
    shift_low();
  }
}

void ArithEncoder::bit(ArithContext& c, int bit) {
  encode((range_ >> kArithProbBits) * c.p, bit);
  arith_detail::update(c, bit);
}

void ArithEncoder::bypass(int bit) {
  encode((range_ >> kArithProbBits) * (kArithProbOne / 2), bit);
}

void ArithEncoder::bits(std::uint32_t v, int n) {
  assert(n >= 0 && n <= kArithMaxEgPrefix);
  for (int i = n - 1; i >= 0; --i) bypass(int((v >> i) & 1));
}

void ArithEncoder::ue(UnsignedContexts& c, std::uint32_t v) {
  assert(v <= kArithMaxUe);
  const std::uint32_t v1 = v + 1;
  const int n = std::bit_width(v1) - 1;
  for (int k = 0; k < n; ++k) bit(c.prefix[std::min(k, kArithEgPrefixContexts - 1)], 1);
  bit(c.prefix[std::min(n, kArithEgPrefixContexts - 1)], 0);
  bits(v1 - (1u << n), n);
}

void ArithEncoder::se(SignedContexts& c, std::int32_t v) {
  assert(v >= -kArithMaxSe && v <= kArithMaxSe);
  bit(c.nonzero, v != 0);
  if (v == 0) return;
  bit(c.sign, v < 0);
  const std::uint32_t m = v < 0 ? 0u - std::uint32_t(v) : std::uint32_t(v);
  ue(c.mag, m - 1);
}

// Low + Range never exceeds 2^33 (it only shrinks between shifts, and a
// shift leaves it below 2^25 << 8), so at most a carry of 1 is pending. A
// top byte of 0xFF might still receive it, so it joins the held-back run
// instead of being written.
void ArithEncoder::shift_low() {
  if (std::uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const std::uint8_t carry = std::uint8_t(low_ >> 32);
    std::uint8_t temp = cache_;
    do {
      out_.push_back(std::uint8_t(temp + carry));
      temp = 0xFF;
    } while (--cache_size_ != 0);
    cache_ = std::uint8_t(low_ >> 24);
  }
  ++cache_size_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

std::vector<std::uint8_t> ArithEncoder::finish() {
  // Five shifts write the held-back bytes and all 32 bits of Low: exactly the
  // bytes the decoder reads, since it shifts in one byte whenever we shift
  // one out, besides its first five.
  for (int i = 0; i < 5; ++i) shift_low();
  std::vector<std::uint8_t> out = std::move(out_);
  *this = ArithEncoder();
  return out;
}

double ArithEncoder::bit_cost(const ArithContext& c, int bit) {
  const double p0 = double(c.p) / kArithProbOne;
  return -std::log2(bit == 0 ? p0 : 1.0 - p0);
}

}  // namespace mm::bs
