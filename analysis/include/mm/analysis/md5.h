// MD5 message digest (RFC 1321), the checksum of decoded pictures (spec.md
// 5.5) for the tools, the conformance suite and the tests. Not for anything security related.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace mm::analysis {

// Incremental MD5: any number of update() calls, then finish(). The result
// does not depend on how the input was split or on the host's byte order.
class Md5 {
 public:
  Md5() { reset(); }

  void update(const void* data, std::size_t n);
  // Pads, returns the 16-byte digest and resets to the empty message, so the
  // object can be reused for another message.
  std::array<std::uint8_t, 16> finish();

 private:
  void reset();
  void process_block(const std::uint8_t* block);

  std::array<std::uint32_t, 4> state_{};
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;       // bytes in buffer_, always < 64
  std::uint64_t total_bytes_ = 0;  // message length so far (mod 2^64)
};

// The digest of data[0, n) as 32 lowercase hex digits.
std::string md5_hex(const void* data, std::size_t n);

// A digest as 32 lowercase hex digits.
std::string to_hex(const std::array<std::uint8_t, 16>& digest);

// The MD5 of a picture's visible area as spec.md 5.5 defines it: `rows` rows
// of `row_bytes` bytes, `stride` bytes apart, padding excluded.
std::string md5_of_rows(const std::uint8_t* data, std::ptrdiff_t stride, std::size_t row_bytes,
                        std::size_t rows);

}  // namespace mm::analysis
