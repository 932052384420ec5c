// Helpers shared by the fuzz targets and the seed maker: how a target reads
// its parameters from the first bytes of an input, and the checksum repair
// that lets mutated streams get past the chunk CRCs to the parsers behind
// them (as libpng's fuzzer ignores CRCs).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "mm/bitstream/crc32.h"
#include "mm/bitstream/stream.h"
#include "mm/bitstream/syntax.h"

namespace mm::fuzz {

// Frames larger than this are refused (settings.max_pixels) or never
// parsed: every buffer of a frame scales with it, and small frames keep the
// runs fast.
inline constexpr std::uint64_t kMaxPixels = 512 * 512;

inline std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

inline bool has_signature(const std::uint8_t* data, std::size_t size) {
  return size >= bs::kSignature.size() && std::memcmp(data, bs::kSignature.data(), bs::kSignature.size()) == 0;
}

// Rewrites the CRC of every chunk whose bytes lie inside the stream, in place.
// Returns the CRC field the last such chunk had before (the fuzzer can set
// it freely, since it is overwritten): a parameter that leaves the stream
// valid.
inline std::uint32_t repair_checksums(std::uint8_t* data, std::size_t size) {
  std::uint32_t old_crc = 0;
  if (!has_signature(data, size)) return old_crc;
  std::size_t pos = bs::kFileHeaderSize;
  while (size - pos >= 12) {
    const std::uint32_t chunk_size = le32(data + pos);
    if (size - pos - 12 < chunk_size) break;
    std::uint8_t* crc = data + pos + 8 + chunk_size;
    old_crc = le32(crc);
    const std::uint32_t v = bs::crc32(data + pos + 4, std::size_t(chunk_size) + 4);
    for (int i = 0; i < 4; ++i) crc[i] = std::uint8_t(v >> (8 * i));
    pos += std::size_t(chunk_size) + 12;
  }
  return old_crc;
}

// fuzz_block_list: 7 bytes of face parameters, then the block list.
struct BlockListParams {
  static constexpr std::size_t kSize = 7;
  std::uint32_t width = 1, height = 1;
  std::uint8_t source_count = 2, motion_model = 0, max_block_log2 = 0;

  // Any bytes give parameters read_face() could pass on: sizes in
  // 1..16384 (the height shrunk to keep within kMaxPixels), 2 or 3 sources
  // (3 only with motion_model 1), max_block_log2 in 0..8.
  static BlockListParams read(const std::uint8_t* p) {
    BlockListParams b;
    b.width = 1 + (std::uint32_t(p[0] | p[1] << 8) % bs::kMaxDimension);
    b.height = 1 + (std::uint32_t(p[2] | p[3] << 8) % bs::kMaxDimension);
    if (std::uint64_t(b.width) * b.height > kMaxPixels) b.height = std::uint32_t(kMaxPixels / b.width);
    b.source_count = std::uint8_t(2 + p[4] % 2);
    b.motion_model = std::uint8_t(b.source_count == 3 ? 1 : p[5] % 2);
    b.max_block_log2 = std::uint8_t(p[6] % (bs::kMaxBlockLog2 + 1));
    return b;
  }
  void write(std::uint8_t* p) const {
    p[0] = std::uint8_t(width - 1);
    p[1] = std::uint8_t((width - 1) >> 8);
    p[2] = std::uint8_t(height - 1);
    p[3] = std::uint8_t((height - 1) >> 8);
    p[4] = std::uint8_t(source_count - 2);
    p[5] = motion_model;
    p[6] = max_block_log2;
  }
};

// fuzz_keyframe: codec (0, 1, or 2 for an unknown one), width - 1 and
// height - 1 (so 1..256), then the payload.
struct KeyframeParams {
  static constexpr std::size_t kSize = 3;
  std::uint8_t codec = 0;
  int width = 1, height = 1;

  static KeyframeParams read(const std::uint8_t* p) {
    return {std::uint8_t(p[0] % 3), 1 + p[1], 1 + p[2]};
  }
  void write(std::uint8_t* p) const {
    p[0] = codec;
    p[1] = std::uint8_t(width - 1);
    p[2] = std::uint8_t(height - 1);
  }
};

}  // namespace mm::fuzz
