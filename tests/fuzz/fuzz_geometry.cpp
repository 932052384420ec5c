// libFuzzer target: node geometry (GEOM chunks, bitstream 2.0). The parser,
// mm::bs::read_geometry, on arbitrary bytes for a small node; what it
// accepts must be in range (blocks inside the node, planes within their
// bounds, in drawing order) and survive a round trip (write_geometry of the
// parsed blocks reads back as the same blocks, and the writer's own read-back
// agrees). Every accepted block is then placed and drawn as motion_model 2
// draws it (core::place_block / draw_placed) through projective params from
// the input, and a planar face drawing the geometry from two sources is
// synthesised: no undefined behaviour, nothing outside the frame.
//
// Input: GeometryParams (fuzz_util.h), then a GEOM payload; or, plain, the
// blocks for the harness to write (a quadtree walk: a flags byte per node,
// bit 0 split, bit 1 present, then u16 disparity and two le32 gradients,
// taken modulo 2^24 + 4097),
// whose read-back must parse and lie within one quantisation step of what
// was asked. A stream (it starts with the signature; its checksums are
// repaired) gives its GEOM chunks with its frame size and, as views, its
// planar frames' params.
#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "fuzz_decode.h"
#include "mm/bitstream/block_list.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/core/block_mover.h"
#include "mm/core/frame_params.h"
#include "mm/core/synthesize.h"

namespace {

using mm::bs::Block;
using mm::bs::NodeGeometry;
using mm::bs::ProjectiveParams;
using mm::fuzz::fail;

bool same(const Block& a, const Block& b) {
  return a.x == b.x && a.y == b.y && a.size_log2 == b.size_log2 && a.source == b.source &&
         a.disparity == b.disparity && a.parallax == b.parallax && a.gradient_x == b.gradient_x &&
         a.gradient_y == b.gradient_y;
}

bool same_blocks(const std::vector<Block>& a, const std::vector<Block>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

mm::RgbImage pattern(std::uint32_t width, std::uint32_t height, int source) {
  mm::RgbImage img{int(width), int(height)};
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = std::uint8_t((i * 2654435761u) >> (13 + source));
  return img;
}

// What read_geometry promises of the blocks it returns.
void check_parsed(const NodeGeometry& g, std::uint32_t width, std::uint32_t height) {
  if (g.max_block_log2 > mm::bs::kMaxBlockLog2 || g.precision_shift > mm::bs::kMaxPrecisionShift)
    fail("read_geometry accepted a header out of range");
  if (g.blocks.size() > std::uint64_t(width) * height) fail("read_geometry returned more blocks than pixels");
  for (std::size_t i = 0; i < g.blocks.size(); ++i) {
    const Block& b = g.blocks[i];
    const std::uint32_t size = 1u << b.size_log2;
    if (b.x >= width || b.y >= height || b.size_log2 > g.max_block_log2 || b.x % size || b.y % size)
      fail("read_geometry returned a block that is not a quadtree node of the image");
    if (b.source != 0 || b.parallax != b.disparity)
      fail("read_geometry returned a block's source or parallax");
    if (std::abs(b.gradient_x) > mm::bs::kMaxGradient || std::abs(b.gradient_y) > mm::bs::kMaxGradient)
      fail("read_geometry returned a gradient out of range");
    if (b.size_log2 < mm::bs::kGradientMinLog2 && (b.gradient_x || b.gradient_y))
      fail("read_geometry returned gradients for a block too small to code them");
    if (i > 0 && mm::bs::drawn_before(b, g.blocks[i - 1], g.max_block_log2))
      fail("read_geometry's blocks are not in drawing order");
  }
}

// The blocks placed and drawn one by one into a layer, then a two-source
// planar face of this geometry (both sources) synthesised at `params`.
void draw(const NodeGeometry& g, std::uint32_t width, std::uint32_t height, const ProjectiveParams& params,
          bool bilinear) {
  const mm::RgbImage src = pattern(width, height, 0), src1 = pattern(width, height, 1);
  const mm::core::Resampling resampling =
      bilinear ? mm::core::Resampling::bilinear : mm::core::Resampling::nearest;
  mm::core::Canvas canvas;
  canvas.reset(int(width), int(height), 1);
  const mm::core::LayerPointers layer = canvas.pointers(0);
  mm::core::SourceParams sp;
  sp.projective = params;
  for (const Block& b : g.blocks) {
    mm::core::PlacedBlock placed;
    if (!mm::core::place_block(b, src, mm::bs::kMotionModelPlanar, sp, resampling, int(width), int(height),
                               placed))
      continue;
    if (!placed.warped || placed.x0 < 0 || placed.y0 < 0 || placed.x1 > int(width) ||
        placed.y1 > int(height) || placed.x0 >= placed.x1 || placed.y0 >= placed.y1)
      fail("place_block placed a planar block outside the frame or empty");
    mm::core::draw_placed(placed, placed.y0, placed.y1, src, layer);
  }
  mm::bs::Face face;
  face.source_count = 2;
  face.motion_model = mm::bs::kMotionModelPlanar;
  face.max_block_log2 = 0;
  face.resampling = bilinear ? 1 : 0;
  for (std::uint8_t s = 0; s < 2; ++s)
    for (Block b : g.blocks) {
      b.source = s;
      face.blocks.push_back(b);
    }
  const std::vector<ProjectiveParams> exact = {params, mm::bs::identity_projective()};
  const mm::RgbImage* sources[2] = {&src, &src1};
  mm::core::SynthesisOptions options;
  options.resampling = resampling;
  mm::core::SynthesisScratch scratch;
  mm::RgbImage view;
  mm::core::synthesize(face, std::span<const mm::RgbImage* const>(sources, 2),
                       mm::core::face_params(face, 21845, &exact), options, scratch, view);
  if (view.width != int(width) || view.height != int(height) ||
      view.pixels.size() != std::size_t(width) * height * 3)
    fail("synthesize made a planar view of the wrong size");
}

// One GEOM payload: parsed, checked, round-tripped, drawn in every view.
void exercise(const std::uint8_t* data, std::size_t size, std::uint32_t width, std::uint32_t height,
              std::uint32_t node_count, const std::vector<ProjectiveParams>& views, bool bilinear) {
  const mm::fuzz::HeapBytes payload(data, size);
  NodeGeometry g;
  std::string error;
  if (!mm::bs::read_geometry(payload.data(), payload.size(), width, height, node_count, g, error)) {
    if (error.empty()) fail("read_geometry failed without a message");
    return;
  }
  check_parsed(g, width, height);
  NodeGeometry written;
  const std::vector<std::uint8_t> again = mm::bs::write_geometry(g, width, height, &written);
  if (!same_blocks(written.blocks, g.blocks)) fail("write_geometry changes the blocks it was given back");
  NodeGeometry back;
  if (!mm::bs::read_geometry(again.data(), again.size(), width, height, node_count, back, error))
    fail("a geometry written again does not parse");
  if (!same_blocks(back.blocks, g.blocks) || back.max_block_log2 != g.max_block_log2 ||
      back.precision_shift != g.precision_shift || back.node_id != g.node_id)
    fail("the round trip changes the geometry");
  for (const ProjectiveParams& p : views) draw(g, width, height, p, bilinear);
}

// Plain mode: a quadtree from the input's bytes, written by the harness.
class PlainTree {
 public:
  PlainTree(mm::bs::ByteReader& r, std::uint32_t width, std::uint32_t height)
      : r_(r), w_(width), h_(height) {}

  void node(std::uint32_t x, std::uint32_t y, int log2, NodeGeometry& g) {
    if (x >= w_ || y >= h_) return;
    const std::uint32_t flags = r_.u8();
    if (log2 > 0 && (flags & 1)) {
      const std::uint32_t half = 1u << (log2 - 1);
      node(x, y, log2 - 1, g);
      node(x + half, y, log2 - 1, g);
      node(x, y + half, log2 - 1, g);
      node(x + half, y + half, log2 - 1, g);
      return;
    }
    if (!(flags & 2)) return;
    Block b;
    b.x = std::uint16_t(x);
    b.y = std::uint16_t(y);
    b.size_log2 = std::uint8_t(log2);
    b.disparity = b.parallax = std::uint16_t(r_.u16());
    // Gradients up to 2^12 beyond their bounds: write_geometry walks an
    // out-of-range target back one step at a time, so an int32's whole
    // range would take up to 2^30 steps (a slow unit, not a finding).
    b.gradient_x = gradient(r_.u32());
    b.gradient_y = gradient(r_.u32());
    g.blocks.push_back(b);
  }

 private:
  static std::int32_t gradient(std::uint32_t v) {
    return std::int32_t(std::int64_t(std::int32_t(v)) % (mm::bs::kMaxGradient + 4097));
  }

  mm::bs::ByteReader& r_;
  std::uint32_t w_, h_;
};

// The writer codes each plane to a value within one step of what it was
// asked (the step of its precision, the target clamped into range).
void check_quantised(const NodeGeometry& asked, const NodeGeometry& coded) {
  if (asked.blocks.size() != coded.blocks.size()) fail("write_geometry dropped or added blocks");
  for (const Block& a : asked.blocks) {
    const auto it = std::find_if(coded.blocks.begin(), coded.blocks.end(), [&](const Block& c) {
      return c.x == a.x && c.y == a.y && c.size_log2 == a.size_log2;
    });
    if (it == coded.blocks.end()) fail("write_geometry lost a block");
    const std::int64_t dstep = std::int64_t(1) << asked.precision_shift;
    if (std::abs(std::int64_t(it->disparity) - a.disparity) > dstep)
      fail("write_geometry misquantised a disparity");
    if (a.size_log2 < mm::bs::kGradientMinLog2) continue;
    const std::int64_t gstep = std::int64_t(1) << mm::bs::gradient_shift(asked.precision_shift, a.size_log2);
    const auto clamp = [](std::int32_t v) {
      return std::clamp<std::int64_t>(v, -mm::bs::kMaxGradient, mm::bs::kMaxGradient);
    };
    if (std::abs(it->gradient_x - clamp(a.gradient_x)) > gstep ||
        std::abs(it->gradient_y - clamp(a.gradient_y)) > gstep)
      fail("write_geometry misquantised a gradient");
  }
}

void plain(const mm::fuzz::GeometryParams& p, const std::uint8_t* data, std::size_t size) {
  mm::bs::ByteReader r(data, size);
  NodeGeometry g;
  g.node_id = r.u8() % p.node_count;
  g.max_block_log2 = std::uint8_t(r.u8() % (mm::bs::kMaxBlockLog2 + 1));
  g.precision_shift = std::uint8_t(r.u8() % (mm::bs::kMaxPrecisionShift + 1));
  PlainTree tree(r, p.width, p.height);
  const std::uint32_t root = 1u << g.max_block_log2;
  for (std::uint32_t y = 0; y < p.height; y += root)
    for (std::uint32_t x = 0; x < p.width; x += root) tree.node(x, y, g.max_block_log2, g);
  NodeGeometry coded;
  const std::vector<std::uint8_t> bytes = mm::bs::write_geometry(g, p.width, p.height, &coded);
  check_quantised(g, coded);
  NodeGeometry back;
  std::string error;
  if (!mm::bs::read_geometry(bytes.data(), bytes.size(), p.width, p.height, p.node_count, back, error))
    fail("write_geometry wrote a payload read_geometry refuses");
  if (!same_blocks(back.blocks, coded.blocks)) fail("write_geometry's read-back differs from the decoder's");
  exercise(bytes.data(), bytes.size(), p.width, p.height, p.node_count, {p.params}, p.bilinear);
}

// Stream mode: every GEOM chunk with the stream's frame size, drawn in the
// views of the planar frames that use its node (at most four), else at the
// identity.
void stream(const std::uint8_t* data, std::size_t size) {
  const mm::fuzz::HeapBytes copy(data, size);
  mm::fuzz::repair_checksums(copy.data(), copy.size());
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(copy.data(), copy.size(), map, error)) return;
  const mm::bs::SequenceHeader& h = map.header;
  if (std::uint64_t(h.width) * h.height > mm::fuzz::kMaxPixels) return;
  std::vector<mm::bs::Face> faces(map.faces.size());
  std::vector<bool> planar(map.faces.size(), false);
  for (std::uint32_t id = 0; id < map.faces.size(); ++id)
    planar[id] = map.faces[id].payload &&
                 mm::bs::read_face(map.faces[id], h, h.node_count, faces[id], error) &&
                 faces[id].motion_model == mm::bs::kMotionModelPlanar;
  for (std::uint32_t node = 0; node < map.geometries.size(); ++node) {
    const mm::bs::ChunkRef& c = map.geometries[node];
    if (!c.payload) continue;
    std::vector<ProjectiveParams> views;
    for (const mm::bs::FrameRecord& fr : map.frames) {
      if (fr.type != mm::bs::FrameType::face || fr.ref_id >= faces.size() || !planar[fr.ref_id]) continue;
      const mm::bs::Face& f = faces[fr.ref_id];
      if (!fr.projective.empty() && fr.projective.size() != f.source_count) continue;
      const mm::core::FrameParams fp =
          mm::core::face_params(f, fr.t, fr.projective.empty() ? nullptr : &fr.projective, fr.t2);
      for (int s = 0; s < f.source_count && views.size() < 4; ++s)
        if (f.node_ids[std::size_t(s)] == node) views.push_back(fp.sources[s].projective);
    }
    if (views.empty()) views.push_back(mm::bs::identity_projective());
    exercise(c.payload, c.size, h.width, h.height, h.node_count, views, true);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mm::fuzz::GeometryParams;
  if (mm::fuzz::has_signature(data, size)) {
    stream(data, size);
    return 0;
  }
  if (size < GeometryParams::kSize) return 0;
  const GeometryParams p = GeometryParams::read(data);
  data += GeometryParams::kSize;
  size -= GeometryParams::kSize;
  if (p.plain)
    plain(p, data, size);
  else
    exercise(data, size, p.width, p.height, p.node_count, {p.params}, p.bilinear);
  return 0;
}
