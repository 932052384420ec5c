// Helpers shared by the fuzz targets and the seed maker: how a target reads
// its parameters from the first bytes of an input, and the checksum repair
// that lets mutated streams get past the chunk CRCs to the parsers behind
// them (as libpng's fuzzer ignores CRCs).
#pragma once

#include <zstd.h>

#include <algorithm>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/crc32.h"
#include "mm/bitstream/stream.h"
#include "mm/bitstream/syntax.h"

namespace mm::fuzz {

// Frames larger than this are refused (settings.max_pixels) or never
// parsed: every buffer of a frame scales with it, and small frames keep the
// runs fast.
inline constexpr std::uint64_t kMaxPixels = 512 * 512;

inline std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}

// An exactly-sized heap copy, so that sanitizers see reads past its end
// (malloc, not new: the alloc-fail target's counter must not see it).
class HeapBytes {
 public:
  HeapBytes(const std::uint8_t* data, std::size_t size)
      : data_(static_cast<std::uint8_t*>(std::malloc(size ? size : 1))), size_(size) {
    if (!data_) std::abort();
    if (size) std::memcpy(data_, data, size);
  }
  explicit HeapBytes(const std::vector<std::uint8_t>& v) : HeapBytes(v.data(), v.size()) {}
  HeapBytes(const HeapBytes&) = delete;
  HeapBytes& operator=(const HeapBytes&) = delete;
  ~HeapBytes() { std::free(data_); }
  std::uint8_t* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  std::uint8_t* data_;
  std::size_t size_;
};

// One zstd frame (level 1: the harness's, so fast) declaring its size.
inline std::vector<std::uint8_t> zstd_frame(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> out(ZSTD_compressBound(size));
  const std::size_t n = ZSTD_compress(out.data(), out.size(), data, size, 1);
  out.resize(ZSTD_isError(n) ? 0 : n);
  return out;
}

// A block list from its plain form: leb128(block_count), then the content,
// which becomes the list's zstd frame.
inline std::vector<std::uint8_t> block_list_from_plain(const std::uint8_t* data, std::size_t size) {
  bs::ByteReader r(data, size);
  const std::uint64_t block_count = r.leb128();
  bs::ByteWriter w;
  w.leb128(block_count);
  w.leb128(r.remaining());
  w.bytes(zstd_frame(r.position(), r.remaining()));
  return std::move(w.data());
}

inline bool has_signature(const std::uint8_t* data, std::size_t size) {
  return size >= bs::kSignature.size() &&
         std::memcmp(data, bs::kSignature.data(), bs::kSignature.size()) == 0;
}

// Rewrites the CRC of every chunk whose bytes lie inside the stream, in place.
// Returns the CRC field the last such chunk had before (the fuzzer can set
// it freely, since it is overwritten): a parameter that leaves the stream
// valid.
inline std::uint32_t repair_checksums(std::uint8_t* data, std::size_t size) {
  std::uint32_t old_crc = 0;
  if (!has_signature(data, size) || size < bs::kFileHeaderSize) return old_crc;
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

// Both record targets can take their record's zstd content in the clear
// ("plain"), compressed by the harness, so that mutations reach the parser
// behind the zstd frame instead of breaking the frame.

// fuzz_block_list: 7 bytes of face parameters, then the block list; plain:
// then leb128(block_count) and the content.
struct BlockListParams {
  static constexpr std::size_t kSize = 7;
  std::uint32_t width = 1, height = 1;
  std::uint8_t source_count = 2, motion_model = 0, max_block_log2 = 0;
  bool plain = false;

  // Any bytes give parameters read_face() could pass on: sizes in
  // 1..16384 (the height shrunk to keep within kMaxPixels), 2 or 3 sources
  // (3 only with motion_model 1), max_block_log2 in 0..8.
  static BlockListParams read(const std::uint8_t* p) {
    BlockListParams b;
    b.width = 1 + (std::uint32_t(p[0] | p[1] << 8) % bs::kMaxDimension);
    b.height = 1 + (std::uint32_t(p[2] | p[3] << 8) % bs::kMaxDimension);
    if (std::uint64_t(b.width) * b.height > kMaxPixels) b.height = std::uint32_t(kMaxPixels / b.width);
    b.source_count = std::uint8_t(2 + (p[4] & 1));
    b.plain = (p[4] & 2) != 0;
    b.motion_model = std::uint8_t(b.source_count == 3 ? 1 : p[5] % 2);
    b.max_block_log2 = std::uint8_t(p[6] % (bs::kMaxBlockLog2 + 1));
    return b;
  }
  void write(std::uint8_t* p) const {
    p[0] = std::uint8_t(width - 1);
    p[1] = std::uint8_t((width - 1) >> 8);
    p[2] = std::uint8_t(height - 1);
    p[3] = std::uint8_t((height - 1) >> 8);
    p[4] = std::uint8_t((source_count - 2) | (plain ? 2 : 0));
    p[5] = motion_model;
    p[6] = max_block_log2;
  }
};

// fuzz_keyframe: codec (0 lossless, 1 AV1, 2 an unknown one, 3 lossless
// with plain residual planes), width - 1 and height - 1 (so 1..256), then
// the payload.
struct KeyframeParams {
  static constexpr std::size_t kSize = 3;
  std::uint8_t codec = 0;
  int width = 1, height = 1;
  bool plain = false;

  static KeyframeParams read(const std::uint8_t* p) {
    const int c = p[0] % 4;
    return {std::uint8_t(c == 3 ? 0 : c), 1 + p[1], 1 + p[2], c == 3};
  }
  void write(std::uint8_t* p) const {
    p[0] = plain ? 3 : codec;
    p[1] = std::uint8_t(width - 1);
    p[2] = std::uint8_t(height - 1);
  }
};

// fuzz_synthesize: BlockListParams, then resampling (bit 0), t and t2 (u32,
// reduced into range), then with motion_model 1 the face's
// source_count^2 endpoint params as in a FACE chunk (12 int64 each, clamped
// into range), then the block list (or, plain, its content).
struct SynthesisParams {
  static constexpr std::size_t kSize = 9;
  std::uint8_t resampling = 1;
  std::uint32_t t = 0, t2 = 0;

  static SynthesisParams read(const std::uint8_t* p, int source_count) {
    SynthesisParams s;
    s.resampling = p[0] & 1;
    s.t = le32(p + 1) % (bs::kTOne + 1);
    s.t2 = source_count == 3 ? le32(p + 5) % (bs::kTOne + 1 - s.t) : 0;
    return s;
  }
  void write(std::uint8_t* p) const {
    p[0] = resampling;
    for (int i = 0; i < 4; ++i) {
      p[1 + i] = std::uint8_t(t >> (8 * i));
      p[5 + i] = std::uint8_t(t2 >> (8 * i));
    }
  }
};

// fuzz_geometry: width - 1 and height - 1 (so 1..64), node_count - 1, flags
// (bit 0: bilinear; bit 1: plain, the rest is not a GEOM payload but blocks
// for the harness to write), then one view's projective params as 12 le32
// offsets from the identity (m0 m1 m3 m4 m6 m7 in steps of 2^3, m2 m5 m8 in
// steps of 2^13, e in steps of 2^9: any value reaches the whole range of
// spec.md 3.6.1, clamped), then the payload.
struct GeometryParams {
  static constexpr std::size_t kSize = 4 + 12 * 4;
  static constexpr std::uint32_t kMaxSide = 64;
  std::uint32_t width = 1, height = 1, node_count = 1;
  bool bilinear = true, plain = false;
  bs::ProjectiveParams params = bs::identity_projective();

  static int step_bits(int i) { return i < 9 ? (i % 3 == 2 ? 13 : 3) : 9; }
  static std::int64_t limit(int i) {
    return i < 9 ? (i % 3 == 2 ? bs::kMaxProjectiveShift : bs::kMaxProjectiveLinear)
                 : bs::kMaxProjectiveEpipole;
  }
  // m0..m8, e0..e2.
  static void fields(const bs::ProjectiveParams& p, std::int64_t (&f)[12]) {
    std::copy(p.m, p.m + 9, f);
    std::copy(p.e, p.e + 3, f + 9);
  }

  static GeometryParams read(const std::uint8_t* p) {
    GeometryParams g;
    g.width = 1 + p[0] % kMaxSide;
    g.height = 1 + p[1] % kMaxSide;
    g.node_count = 1 + p[2];
    g.bilinear = (p[3] & 1) != 0;
    g.plain = (p[3] & 2) != 0;
    std::int64_t f[12];
    fields(bs::identity_projective(), f);
    for (int i = 0; i < 12; ++i) {
      const auto offset = std::int64_t(std::int32_t(le32(p + 4 + 4 * i)));
      f[i] = std::clamp(f[i] + offset * (std::int64_t(1) << step_bits(i)), -limit(i), limit(i));
    }
    std::copy(f, f + 9, g.params.m);
    std::copy(f + 9, f + 12, g.params.e);
    return g;
  }
  // The params rounded to the nearest value the offsets can say.
  void write(std::uint8_t* p) const {
    p[0] = std::uint8_t(width - 1);
    p[1] = std::uint8_t(height - 1);
    p[2] = std::uint8_t(node_count - 1);
    p[3] = std::uint8_t((bilinear ? 1 : 0) | (plain ? 2 : 0));
    std::int64_t base[12], f[12];
    fields(bs::identity_projective(), base);
    fields(params, f);
    for (int i = 0; i < 12; ++i) {
      const std::int64_t step = std::int64_t(1) << step_bits(i);
      const std::int64_t o = bs::floor_div(f[i] - base[i] + step / 2, step);
      const auto v = std::uint32_t(std::int32_t(std::clamp<std::int64_t>(o, INT32_MIN, INT32_MAX)));
      for (int k = 0; k < 4; ++k) p[4 + 4 * i + k] = std::uint8_t(v >> (8 * k));
    }
  }
};

}  // namespace mm::fuzz
