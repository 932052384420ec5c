#include "mm/bitstream/block_list.h"

#include <zstd.h>

#include <algorithm>
#include <map>
#include <tuple>

#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/fixed_point.h"

namespace mm::bs {
namespace {

// Interleaves the bits of x and y (x in the even bits): the depth-first Z
// order of quadtree nodes inside one root.
std::uint32_t morton(std::uint32_t x, std::uint32_t y) {
  std::uint32_t m = 0;
  for (int b = 0; b < 16; ++b) m |= ((x >> b) & 1u) << (2 * b) | ((y >> b) & 1u) << (2 * b + 1);
  return m;
}

// Coding order of a block within its source: root row, root column, then Z.
std::tuple<std::uint32_t, std::uint32_t, std::uint32_t> coding_key(const Block& b, int root_log2) {
  const std::uint32_t mask = (1u << root_log2) - 1;
  return {std::uint32_t(b.y) >> root_log2, std::uint32_t(b.x) >> root_log2, morton(b.x & mask, b.y & mask)};
}

enum Stream { kStructure, kQuadraticFlags, kDisparity, kLinear, kQuadratic, kParallax, kStreamCount };

struct Predictor {
  std::int64_t disparity = 0, lx = 0, ly = 0, qx = 0, qy = 0, parallax = 0;
};

// Quadtree nodes outside the image are not coded at all.
bool inside(std::uint32_t x, std::uint32_t y, std::uint32_t w, std::uint32_t h) {
  return x < w && y < h;
}

struct Encoder {
  std::uint32_t width, height;
  std::uint8_t motion_model;
  const std::map<std::tuple<std::uint32_t, std::uint32_t, int>, const Block*>& leaves;
  const std::map<std::tuple<std::uint32_t, std::uint32_t, int>, bool>& has_descendant;
  BitWriter structure, quadratic_flags;
  ByteWriter disparity, linear, quadratic, parallax;
  Predictor pred;

  void leaf(const Block& b) {
    disparity.se(std::int64_t(b.disparity) - pred.disparity);
    pred.disparity = b.disparity;
    if (motion_model == 1) {
      parallax.se(std::int64_t(b.parallax) - pred.parallax);
      pred.parallax = b.parallax;
      return;
    }
    linear.se(b.linear_x - pred.lx);
    linear.se(b.linear_y - pred.ly);
    pred.lx = b.linear_x;
    pred.ly = b.linear_y;
    quadratic_flags.bit(b.has_quadratic);
    if (b.has_quadratic) {
      quadratic.se(b.quadratic_x - pred.qx);
      quadratic.se(b.quadratic_y - pred.qy);
      pred.qx = b.quadratic_x;
      pred.qy = b.quadratic_y;
    }
  }

  void node(std::uint32_t x, std::uint32_t y, int log2) {
    if (!inside(x, y, width, height)) return;
    const auto it = leaves.find({x, y, log2});
    const bool split = it == leaves.end() && log2 > 0 && has_descendant.count({x, y, log2});
    if (log2 > 0) structure.bit(split);
    if (split) {
      const std::uint32_t half = 1u << (log2 - 1);
      node(x, y, log2 - 1);
      node(x + half, y, log2 - 1);
      node(x, y + half, log2 - 1);
      node(x + half, y + half, log2 - 1);
      return;
    }
    structure.bit(it != leaves.end());  // present
    if (it != leaves.end()) leaf(*it->second);
  }
};

struct Decoder {
  std::uint32_t width, height;
  std::uint8_t source, motion_model;
  BitReader structure, quadratic_flags;
  ByteReader disparity, linear, quadratic, parallax;
  Predictor pred;
  std::vector<Block>& out;
  std::uint64_t limit;
  bool ok = true;

  bool value_ok(std::int64_t v) { return v >= -kMaxCoefficient && v <= kMaxCoefficient; }

  // A residual too large for any field ends the list before the prediction
  // sum could overflow (fields span at most 2^21, so residuals 2^22).
  std::int64_t residual(ByteReader& r) {
    const std::int64_t v = r.se();
    if (v < -(std::int64_t(1) << 22) || v > (std::int64_t(1) << 22)) {
      ok = false;
      return 0;
    }
    return v;
  }

  void leaf(std::uint32_t x, std::uint32_t y, int log2) {
    if (out.size() >= limit) {
      ok = false;
      return;
    }
    Block b;
    b.x = std::uint16_t(x);
    b.y = std::uint16_t(y);
    b.size_log2 = std::uint8_t(log2);
    b.source = source;
    const std::int64_t d = pred.disparity + residual(disparity);
    if (d < 0 || d > 0xFFFF) ok = false;
    b.disparity = std::uint16_t(d);
    pred.disparity = d;
    if (motion_model == 1) {
      const std::int64_t par = pred.parallax + residual(parallax);
      if (par < 0 || par > 0xFFFF) ok = false;
      b.parallax = std::uint16_t(par);
      pred.parallax = par;
      out.push_back(b);
      return;
    }
    const std::int64_t lx = pred.lx + residual(linear);
    const std::int64_t ly = pred.ly + residual(linear);
    if (!value_ok(lx) || !value_ok(ly)) ok = false;
    b.linear_x = std::int32_t(lx);
    b.linear_y = std::int32_t(ly);
    pred.lx = lx;
    pred.ly = ly;
    b.has_quadratic = quadratic_flags.bit();
    if (b.has_quadratic) {
      const std::int64_t qx = pred.qx + residual(quadratic);
      const std::int64_t qy = pred.qy + residual(quadratic);
      if (!value_ok(qx) || !value_ok(qy)) ok = false;
      b.quadratic_x = std::int32_t(qx);
      b.quadratic_y = std::int32_t(qy);
      pred.qx = qx;
      pred.qy = qy;
    }
    out.push_back(b);
  }

  void node(std::uint32_t x, std::uint32_t y, int log2) {
    if (!ok || !inside(x, y, width, height)) return;
    const bool split = log2 > 0 && structure.bit();
    if (split) {
      const std::uint32_t half = 1u << (log2 - 1);
      node(x, y, log2 - 1);
      node(x + half, y, log2 - 1);
      node(x, y + half, log2 - 1);
      node(x + half, y + half, log2 - 1);
      return;
    }
    if (structure.bit()) leaf(x, y, log2);
    if (!structure.ok()) ok = false;
  }
};

// An upper bound on the bytes a Zstandard frame can decompress to, from its
// block headers (RFC 8878, 3.1.1.2): a Raw or RLE block regenerates exactly
// Block_Size bytes, a Compressed block at most Block_Maximum_Size (128 KiB).
// So a frame of N bytes gives at most about 32768 * N bytes, whatever its
// Frame_Content_Size says. `data` is already known to be exactly one frame
// (ZSTD_findFrameCompressedSize); 0 if the walk finds it is not.
std::uint64_t zstd_output_bound(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  const std::uint8_t descriptor = data[4];
  const unsigned fcs_flag = descriptor >> 6, single_segment = (descriptor >> 5) & 1,
                 did_flag = descriptor & 3;
  static constexpr std::size_t kDictionaryIdBytes[4] = {0, 1, 2, 4};
  const std::size_t fcs_bytes = fcs_flag ? std::size_t(1) << fcs_flag : single_segment;
  std::size_t pos = 5 + (single_segment ? 0 : 1) + kDictionaryIdBytes[did_flag] + fcs_bytes;
  std::uint64_t bound = 0;
  for (bool last = false; !last;) {
    if (pos > size || size - pos < 3) return 0;
    const std::uint32_t header =
        data[pos] | std::uint32_t(data[pos + 1]) << 8 | std::uint32_t(data[pos + 2]) << 16;
    pos += 3;
    last = header & 1;
    const std::size_t block_size = header >> 3;
    std::size_t stored = block_size;
    switch ((header >> 1) & 3) {
      case 0: bound += block_size; break;  // Raw
      case 1:                              // RLE: one byte, repeated
        bound += block_size;
        stored = 1;
        break;
      case 2: bound += ZSTD_BLOCKSIZE_MAX; break;  // Compressed
      default: return 0;                           // Reserved
    }
    if (size - pos < stored) return 0;
    pos += stored;
  }
  return bound;
}

}  // namespace

bool drawn_before(const Block& a, const Block& b, int max_block_log2) {
  if (a.disparity != b.disparity) return a.disparity < b.disparity;
  if (a.source != b.source) return a.source < b.source;
  return coding_key(a, max_block_log2) < coding_key(b, max_block_log2);
}

void sort_into_drawing_order(std::vector<Block>& blocks, int max_block_log2) {
  std::stable_sort(blocks.begin(), blocks.end(), [max_block_log2](const Block& a, const Block& b) {
    return drawn_before(a, b, max_block_log2);
  });
}

std::vector<std::uint8_t> write_block_list(const Face& face, std::uint32_t width, std::uint32_t height,
                                           int zstd_level) {
  ByteWriter content;
  std::vector<std::uint8_t> streams[kStreamCount];
  for (std::uint8_t s = 0; s < face.source_count; ++s) {
    std::map<std::tuple<std::uint32_t, std::uint32_t, int>, const Block*> leaves;
    std::map<std::tuple<std::uint32_t, std::uint32_t, int>, bool> has_descendant;
    for (const Block& b : face.blocks) {
      if (b.source != s) continue;
      leaves[{b.x, b.y, b.size_log2}] = &b;
      for (int l = b.size_log2 + 1; l <= face.max_block_log2; ++l) {
        const std::uint32_t mask = ~((1u << l) - 1);
        has_descendant[{b.x & mask, b.y & mask, l}] = true;
      }
    }
    Encoder enc{width, height, face.motion_model, leaves, has_descendant, {}, {}, {}, {}, {}, {}, {}};
    const std::uint32_t root = 1u << face.max_block_log2;
    for (std::uint32_t y = 0; y < height; y += root)
      for (std::uint32_t x = 0; x < width; x += root) enc.node(x, y, face.max_block_log2);
    // Each source's bits start on a byte boundary.
    auto append = [](std::vector<std::uint8_t>& to, const std::vector<std::uint8_t>& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    append(streams[kStructure], enc.structure.data());
    append(streams[kQuadraticFlags], enc.quadratic_flags.data());
    append(streams[kDisparity], enc.disparity.data());
    append(streams[kLinear], enc.linear.data());
    append(streams[kQuadratic], enc.quadratic.data());
    append(streams[kParallax], enc.parallax.data());
  }
  for (const auto& st : streams) {
    content.leb128(st.size());
    content.bytes(st);
  }
  std::vector<std::uint8_t> packed(ZSTD_compressBound(content.size()));
  const std::size_t n =
      ZSTD_compress(packed.data(), packed.size(), content.data().data(), content.size(), zstd_level);
  packed.resize(ZSTD_isError(n) ? 0 : n);

  ByteWriter out;
  out.leb128(face.blocks.size());
  out.leb128(content.size());
  out.bytes(packed);
  return out.data();
}

bool read_block_list(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
                     Face& face, std::string& error) {
  ByteReader r(data, size);
  const std::uint64_t block_count = r.leb128();
  const std::uint64_t content_size = r.leb128();
  const std::uint64_t pixels = std::uint64_t(width) * height;
  if (!r.ok()) return error = "block list header is truncated", false;
  // Size every table only after checking what sizes it.
  if (block_count > pixels * face.source_count)
    return error = "block_count " + std::to_string(block_count) + " exceeds the face's pixels", false;
  const std::uint64_t content_limit = 1024 + 48 * block_count + face.source_count * pixels / 2;
  if (content_size > content_limit)
    return error = "block list content_size " + std::to_string(content_size) + " exceeds its limit", false;
  const std::size_t packed_size = r.remaining();
  const std::uint8_t* packed = r.take(packed_size);
  if (ZSTD_findFrameCompressedSize(packed, packed_size) != packed_size)
    return error = "block list is not exactly one zstd frame", false;
  const unsigned long long declared = ZSTD_getFrameContentSize(packed, packed_size);
  if (declared != content_size) return error = "block list zstd frame does not declare content_size", false;
  // The content buffer is sized from content_size only once the frame's
  // blocks can produce that many bytes: within ContentLimit alone, a frame
  // of a few bytes could make it tens of GB (spec.md 4.2, 9). A frame
  // that cannot is corrupt anyway (4.2): this finds it before allocating.
  if (content_size > zstd_output_bound(packed, packed_size))
    return error = "block list zstd frame is corrupt", false;
  std::vector<std::uint8_t> content(static_cast<std::size_t>(content_size));  // within the bound above: it fits
  const std::size_t got = ZSTD_decompress(content.data(), content.size(), packed, packed_size);
  if (ZSTD_isError(got) || got != content_size) return error = "block list zstd frame is corrupt", false;

  ByteReader c(content.data(), content.size());
  const std::uint8_t* stream[kStreamCount];
  std::size_t stream_size[kStreamCount];
  for (int s = 0; s < kStreamCount; ++s) {
    stream_size[s] = std::size_t(c.leb128());
    stream[s] = c.take(stream_size[s]);
  }
  if (!c.ok() || c.remaining() != 0) return error = "block list streams do not add up to content_size", false;

  face.blocks.clear();
  // Each block costs at least its present bit in the structure stream and
  // its disparity_delta byte: a bound from bytes that exist, where
  // block_count alone could reserve gigabytes for a list of a few bytes.
  face.blocks.reserve(std::size_t(std::min<std::uint64_t>(
      {block_count, 8 * std::uint64_t(stream_size[kStructure]), std::uint64_t(stream_size[kDisparity])})));
  BitReader structure(stream[kStructure], stream_size[kStructure]);
  BitReader quadratic_flags(stream[kQuadraticFlags], stream_size[kQuadraticFlags]);
  ByteReader disparity(stream[kDisparity], stream_size[kDisparity]);
  ByteReader linear(stream[kLinear], stream_size[kLinear]);
  ByteReader quadratic(stream[kQuadratic], stream_size[kQuadratic]);
  ByteReader parallax(stream[kParallax], stream_size[kParallax]);
  const std::uint32_t root = 1u << face.max_block_log2;
  for (std::uint8_t s = 0; s < face.source_count; ++s) {
    Decoder dec{width,     height,   s,  face.motion_model, structure,  quadratic_flags, disparity, linear,
                quadratic, parallax, {}, face.blocks,       block_count};
    for (std::uint32_t y = 0; y < height && dec.ok; y += root)
      for (std::uint32_t x = 0; x < width && dec.ok; x += root) dec.node(x, y, face.max_block_log2);
    if (!dec.ok || !dec.structure.ok() || !dec.quadratic_flags.ok() || !dec.disparity.ok() ||
        !dec.linear.ok() || !dec.quadratic.ok() || !dec.parallax.ok())
      return error = "block list of source " + std::to_string(s) + " is malformed or out of range", false;
    // Carry the readers' positions on to the next source; bit streams
    // restart on a byte boundary.
    structure = BitReader(stream[kStructure] + dec.structure.bytes_used(),
                          stream_size[kStructure] - dec.structure.bytes_used());
    quadratic_flags = BitReader(stream[kQuadraticFlags] + dec.quadratic_flags.bytes_used(),
                                stream_size[kQuadraticFlags] - dec.quadratic_flags.bytes_used());
    stream[kStructure] += dec.structure.bytes_used();
    stream_size[kStructure] -= dec.structure.bytes_used();
    stream[kQuadraticFlags] += dec.quadratic_flags.bytes_used();
    stream_size[kQuadraticFlags] -= dec.quadratic_flags.bytes_used();
    disparity = dec.disparity;
    linear = dec.linear;
    quadratic = dec.quadratic;
    parallax = dec.parallax;
  }
  if (stream_size[kStructure] || stream_size[kQuadraticFlags] || disparity.remaining() ||
      linear.remaining() || quadratic.remaining() || parallax.remaining())
    return error = "block list has data after its last block", false;
  if (face.blocks.size() != block_count)
    return error = "block list holds " + std::to_string(face.blocks.size()) + " blocks, header says " +
                   std::to_string(block_count),
           false;
  sort_into_drawing_order(face.blocks, face.max_block_log2);
  return true;
}

}  // namespace mm::bs
