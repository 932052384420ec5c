// Little-endian byte writer and reader (spec.md 3.1 descriptors). The reader
// has a sticky error flag in the manner of dav1d's bit reader: after the first
// overrun every read returns 0 and ok() stays false, so parsers check once.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace mm::bs {

class ByteWriter {
 public:
  void u8(std::uint32_t v) { bytes_.push_back(std::uint8_t(v)); }
  void u16(std::uint32_t v) { put_le(v, 2); }
  void u32(std::uint32_t v) { put_le(v, 4); }
  void u64(std::uint64_t v) { put_le(v, 8); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  // leb128(): 7 bits per byte, least significant group first.
  void leb128(std::uint64_t v) {
    do {
      std::uint8_t b = std::uint8_t(v & 0x7F);
      v >>= 7;
      if (v) b |= 0x80;
      bytes_.push_back(b);
    } while (v);
  }
  // se(): a signed value as leb128 of its zigzag mapping 0, -1, 1, -2, ...
  void se(std::int64_t v) { leb128((std::uint64_t(v) << 1) ^ std::uint64_t(v >> 63)); }
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
  }
  void bytes(const std::vector<std::uint8_t>& v) { bytes_.insert(bytes_.end(), v.begin(), v.end()); }

  std::vector<std::uint8_t>& data() { return bytes_; }
  const std::vector<std::uint8_t>& data() const { return bytes_; }
  std::size_t size() const { return bytes_.size(); }

 private:
  void put_le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(std::uint8_t(v >> (8 * i)));
  }
  std::vector<std::uint8_t> bytes_;
};

class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}

  bool ok() const { return ok_; }
  std::size_t remaining() const { return std::size_t(end_ - p_); }
  const std::uint8_t* position() const { return p_; }

  std::uint32_t u8() { return std::uint32_t(get_le(1)); }
  std::uint32_t u16() { return std::uint32_t(get_le(2)); }
  std::uint32_t u32() { return std::uint32_t(get_le(4)); }
  std::uint64_t u64() { return get_le(8); }
  double f64() { return std::bit_cast<double>(u64()); }
  // At most 10 bytes; a longer or overlong encoding is an error.
  std::uint64_t leb128() {
    std::uint64_t v = 0;
    for (int i = 0; i < 10; ++i) {
      if (!need(1)) return 0;
      const std::uint8_t b = *p_++;
      if (i == 9 && b > 1) return fail();
      v |= std::uint64_t(b & 0x7F) << (7 * i);
      if (!(b & 0x80)) return v;
    }
    return fail();
  }
  std::int64_t se() {
    const std::uint64_t u = leb128();
    return std::int64_t(u >> 1) ^ -std::int64_t(u & 1);
  }
  // Returns a pointer to n bytes and skips them, or nullptr on overrun.
  const std::uint8_t* take(std::size_t n) {
    if (!need(n)) return nullptr;
    const std::uint8_t* p = p_;
    p_ += n;
    return p;
  }
  void invalidate() { fail(); }

 private:
  bool need(std::size_t n) {
    if (!ok_ || remaining() < n) {
      fail();
      return false;
    }
    return true;
  }
  std::uint64_t fail() {
    ok_ = false;
    p_ = end_;
    return 0;
  }
  std::uint64_t get_le(int n) {
    if (!need(std::size_t(n))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t(p_[i]) << (8 * i);
    p_ += n;
    return v;
  }

  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool ok_ = true;
};

// Bits packed most significant first (spec.md 3.1, f(1)).
class BitWriter {
 public:
  void bit(bool b) {
    if (count_ % 8 == 0) bytes_.push_back(0);
    if (b) bytes_.back() |= std::uint8_t(0x80u >> (count_ % 8));
    ++count_;
  }
  const std::vector<std::uint8_t>& data() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t count_ = 0;
};

class BitReader {
 public:
  BitReader(const std::uint8_t* data, std::size_t size) : data_(data), bits_(size * 8) {}
  bool bit() {
    if (pos_ >= bits_) {
      ok_ = false;
      return false;
    }
    const bool b = (data_[pos_ / 8] >> (7 - pos_ % 8)) & 1;
    ++pos_;
    return b;
  }
  bool ok() const { return ok_; }
  // Bits left after the last one read must all be zero padding.
  bool padding_is_zero() const {
    for (std::size_t p = pos_; p < bits_; ++p)
      if ((data_[p / 8] >> (7 - p % 8)) & 1) return false;
    return true;
  }
  std::size_t bytes_used() const { return (pos_ + 7) / 8; }

 private:
  const std::uint8_t* data_;
  std::size_t bits_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace mm::bs
