// Written from the description in RFC 1321, section 3: a 4-word state, 64-byte
// blocks of 16 little-endian words, four rounds of 16 steps each, and the
// message padded with 0x80, zeros and its bit length (little-endian, 64 bits).
#include "mm/analysis/md5.h"

#include <algorithm>
#include <cstring>

namespace mm::analysis {
namespace {

// T[i] = floor(2^32 * |sin(i + 1)|), i = 0..63 (RFC 1321, 3.4).
constexpr std::uint32_t kT[64] = {
    0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613, 0xfd469501,
    0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193, 0xa679438e, 0x49b40821,
    0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d, 0x02441453, 0xd8a1e681, 0xe7d3fbc8,
    0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed, 0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a,
    0xfffa3942, 0x8771f681, 0x6d9d6122, 0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70,
    0x289b7ec6, 0xeaa127fa, 0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665,
    0xf4292244, 0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
    0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb, 0xeb86d391,
};

// Left-rotation amounts, four per round (RFC 1321, 3.4).
constexpr int kShift[4][4] = {{7, 12, 17, 22}, {5, 9, 14, 20}, {4, 11, 16, 23}, {6, 10, 15, 21}};

constexpr std::uint32_t rotl(std::uint32_t x, int s) {
  return (x << s) | (x >> (32 - s));
}

}  // namespace

void Md5::reset() {
  // Word A..D initial values (RFC 1321, 3.3), low-order byte first.
  state_ = {0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476};
  buffered_ = 0;
  total_bytes_ = 0;
}

void Md5::process_block(const std::uint8_t* block) {
  // Words are assembled from bytes, least significant first, so the result
  // is the same on any host byte order.
  std::uint32_t x[16];
  for (int i = 0; i < 16; ++i) {
    const std::uint8_t* p = block + 4 * i;
    x[i] = std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
           (std::uint32_t(p[3]) << 24);
  }

  std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
  for (int i = 0; i < 64; ++i) {
    const int round = i / 16;
    std::uint32_t f = 0;
    int k = 0;  // which message word this step uses
    switch (round) {
      case 0:  // F(X,Y,Z) = XY v not(X) Z
        f = (b & c) | (~b & d);
        k = i;
        break;
      case 1:  // G(X,Y,Z) = XZ v Y not(Z)
        f = (b & d) | (c & ~d);
        k = (5 * i + 1) % 16;
        break;
      case 2:  // H(X,Y,Z) = X xor Y xor Z
        f = b ^ c ^ d;
        k = (3 * i + 5) % 16;
        break;
      default:  // I(X,Y,Z) = Y xor (X v not(Z))
        f = c ^ (b | ~d);
        k = (7 * i) % 16;
        break;
    }
    // a = b + ((a + f(b,c,d) + X[k] + T[i]) <<< s), then rotate the roles.
    const std::uint32_t sum = a + f + x[k] + kT[i];
    const std::uint32_t next_b = b + rotl(sum, kShift[round][i % 4]);
    a = d;
    d = c;
    c = b;
    b = next_b;
  }
  state_[0] += a;
  state_[1] += b;
  state_[2] += c;
  state_[3] += d;
}

void Md5::update(const void* data, std::size_t n) {
  if (n == 0) return;  // data may be null then
  const auto* in = static_cast<const std::uint8_t*>(data);
  total_bytes_ += n;

  if (buffered_ > 0) {
    const std::size_t take = std::min(n, buffer_.size() - buffered_);
    std::memcpy(buffer_.data() + buffered_, in, take);
    buffered_ += take;
    in += take;
    n -= take;
    if (buffered_ < buffer_.size()) return;
    process_block(buffer_.data());
    buffered_ = 0;
  }
  for (; n >= 64; in += 64, n -= 64) process_block(in);
  if (n > 0) {
    std::memcpy(buffer_.data(), in, n);
    buffered_ = n;
  }
}

std::array<std::uint8_t, 16> Md5::finish() {
  // Length in bits, taken before padding (RFC 1321, 3.2: mod 2^64).
  const std::uint64_t bit_length = total_bytes_ * 8;

  // One 0x80 byte, then zeros up to 56 mod 64 (RFC 1321, 3.1).
  std::uint8_t padding[72] = {0x80};
  const std::size_t pad = buffered_ < 56 ? 56 - buffered_ : 120 - buffered_;
  update(padding, pad);

  std::uint8_t length[8];
  for (int i = 0; i < 8; ++i) length[i] = std::uint8_t(bit_length >> (8 * i));
  update(length, sizeof length);
  // buffered_ is now 0: the last block has been processed.

  // The digest is A, B, C, D, each low-order byte first (RFC 1321, 3.5).
  std::array<std::uint8_t, 16> digest{};
  for (std::size_t w = 0; w < 4; ++w) {
    for (std::size_t i = 0; i < 4; ++i) digest[4 * w + i] = std::uint8_t(state_[w] >> (8 * i));
  }
  reset();
  return digest;
}

std::string md5_hex(const void* data, std::size_t n) {
  Md5 md5;
  md5.update(data, n);
  return to_hex(md5.finish());
}

std::string md5_of_rows(const std::uint8_t* data, std::ptrdiff_t stride, std::size_t row_bytes,
                        std::size_t rows) {
  Md5 md5;
  for (std::size_t y = 0; y < rows; ++y) md5.update(data + std::ptrdiff_t(y) * stride, row_bytes);
  return to_hex(md5.finish());
}

std::string to_hex(const std::array<std::uint8_t, 16>& digest) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(32);
  for (const std::uint8_t byte : digest) {
    hex.push_back(kHex[byte >> 4]);
    hex.push_back(kHex[byte & 0x0f]);
  }
  return hex;
}

}  // namespace mm::analysis
