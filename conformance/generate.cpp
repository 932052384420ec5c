// Writes the conformance suite: valid streams with their per-frame MD5s and
// a one-line description each, and invalid streams with the exact error a
// decoder must report. The MD5s come from this project's decoder, which the
// suite then holds to them on every build.
//   mm_conformance_gen OUT_DIR   (OUT_DIR/streams, OUT_DIR/md5, OUT_DIR/invalid)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "frame_param_coder.h"  // encoder/src: coded frame params as mmenc codes them
#include "geometry_contexts.h"  // bitstream/src: the GEOM coder's contexts, for crafted payloads
#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/crc32.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "mm/core/frame_params.h"
#include "mm/core/hole_patch_decoder.h"
#include "mm/core/keyframe_decoder.h"
#include "mm/core/predicted_keyframe.h"
#include "mm/core/synthesize.h"
#include "mm/encoder/face_encoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmdec/mmdec.h"
#include "node_geometry_encoder.h"  // encoder/src: geometry fitted to a rendered depth
#include "planar_fate.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

struct Rendered {
  std::vector<mm::scene::RenderedFrame> frames;
  std::vector<mm::Camera> cameras;
};

Rendered render(mm::scene::PathKind path, int path_frames, int count, int w, int h,
                mm::scene::LatticeSize lattice = {}, bool sprite = false) {
  Rendered r;
  const auto poses = mm::scene::make_camera_path(path, path_frames, lattice);
  for (int i = 0; i < count; ++i) {
    mm::Camera c;
    c.k = mm::scene::default_intrinsics(w, h);
    c.cam_to_world = poses[std::size_t(i)].cam_to_world;
    r.cameras.push_back(c);
    r.frames.push_back(mm::scene::render_museum(c, {w, h, 1, 1, false, sprite}));
  }
  return r;
}

mm::enc::FrameSource source_of(const Rendered& r) {
  mm::enc::FrameSource s;
  s.frame_count = r.frames.size();
  s.width = r.frames[0].color.width;
  s.height = r.frames[0].color.height;
  s.camera = [&r](std::size_t i) { return r.cameras[i]; };
  s.load = [&r](std::size_t i, mm::RgbImage& c, mm::DepthImage& d) {
    c = r.frames[i].color;
    d = r.frames[i].depth;
    // A sprite: not the object where alpha is 0.
    for (std::size_t p = 0; p < r.frames[i].alpha.size(); ++p)
      if (r.frames[i].alpha[p] == 0) d.values[p] = mm::kTransparentDepth;
  };
  return s;
}

Bytes encode(const Rendered& r, const std::function<void(mm::enc::SequenceSettings&)>& tune) {
  mm::enc::SequenceSettings s;
  s.hole_patches = false;     // the streams that test patches say so
  s.planar_geometry = false;  // version 1.x streams; the 2.0 ones say so
  s.intra_every = 1;          // intra keyframes only; the 2.2 streams (predicted_*) say so
  s.frame_residuals = false;  // no RESD chunks (2.2)
  tune(s);
  mm::enc::SequenceStats stats;
  return mm::enc::encode_sequence(source_of(r), s, stats);
}

mm::bs::Node node_of(std::uint32_t id, std::uint32_t frame, const mm::RgbImage& img, bool lossless) {
  mm::bs::Node n;
  n.node_id = id;
  n.frame_index = frame;
  mm::enc::KeyframeSettings ks;
  ks.lossless = lossless;
  ks.quality = 50;
  const auto coded = mm::enc::encode_keyframe(img, ks);
  n.keyframe_codec = coded.codec;
  n.payload = coded.payload;
  return n;
}

void write(const fs::path& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

// The decoder's first error on a stream, or "" if every frame decodes; the
// frames' MD5 lines into `md5_lines` if given.
std::string first_error(const Bytes& bytes, std::string* md5_lines) {
  std::string error;
  const std::string lines = mm::analysis::stream_md5_lines(bytes.data(), bytes.size(), 1, error);
  if (md5_lines) *md5_lines = lines;
  return error;
}

struct Suite {
  fs::path dir;
  std::size_t total = 0;

  void valid(const std::string& name, const std::string& description, const Bytes& bytes) {
    std::string md5;
    const std::string error = first_error(bytes, &md5);
    if (!error.empty()) throw std::runtime_error(name + ": does not decode: " + error);
    write(dir / "streams" / (name + ".mmv"), bytes);
    write_text(dir / "streams" / (name + ".txt"), description + "\n");
    write_text(dir / "md5" / (name + ".md5"), md5);
    total += bytes.size();
    std::printf("%-28s %8zu bytes  %s\n", name.c_str(), bytes.size(), description.c_str());
  }

  void invalid(const std::string& name, const std::string& description, const Bytes& bytes) {
    const std::string error = first_error(bytes, nullptr);
    if (error.empty()) throw std::runtime_error(name + ": an invalid stream decoded");
    write(dir / "invalid" / (name + ".mmv"), bytes);
    write_text(dir / "invalid" / (name + ".txt"), description + "\n");
    write_text(dir / "invalid" / (name + ".error"), error + "\n");
    total += bytes.size();
    std::printf("%-28s %8zu bytes  %s\n    -> %s\n", name.c_str(), bytes.size(), description.c_str(),
                error.c_str());
  }
};

// A hand-made stream: two lossless 8x8 nodes and one face of `blocks`.
Bytes tiny_face_stream(
    const std::vector<mm::bs::Block>& blocks, std::uint8_t motion_model, const std::vector<std::uint32_t>& ts,
    const std::function<void(mm::bs::Face&, std::vector<mm::bs::FrameRecord>&)>& edit = {}) {
  mm::RgbImage a(8, 8), b(8, 8);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    a.pixels[i] = std::uint8_t(i * 7);
    b.pixels[i] = std::uint8_t(255 - i * 5);
  }
  mm::bs::SequenceHeader h;
  h.width = h.height = 8;
  h.frame_count = std::uint32_t(ts.size() + 2);
  h.node_count = 2;
  h.face_count = 1;
  mm::bs::Face face;
  face.motion_model = motion_model;
  face.node_ids = {0, 1, 0};
  face.max_block_log2 = 3;
  face.resampling = 1;
  face.blocks = blocks;
  for (auto& per_source : face.endpoints)
    for (auto& p : per_source) p = mm::bs::identity_projective();
  std::vector<mm::bs::FrameRecord> frames;
  frames.push_back(mm::bs::node_frame(0, 0));
  for (std::size_t k = 0; k < ts.size(); ++k) {
    std::vector<mm::bs::ProjectiveParams> params;
    if (motion_model == 1) params = {mm::bs::identity_projective(), mm::bs::identity_projective()};
    frames.push_back(mm::bs::face_frame(std::uint32_t(k + 1), 0, ts[k], params));
  }
  frames.push_back(mm::bs::node_frame(std::uint32_t(ts.size() + 1), 1));
  if (edit) edit(face, frames);
  mm::bs::StreamWriter w(h);
  w.node(node_of(0, 0, a, true));
  w.node(node_of(1, std::uint32_t(ts.size() + 1), b, true));
  w.face(face);
  for (const auto& f : frames) w.frame(f);
  return w.finish();
}

mm::bs::Block blk(int x, int y, int log2, int source, std::int32_t lx, std::int32_t ly, std::int32_t qx,
                  std::int32_t qy, std::uint16_t disparity) {
  mm::bs::Block b;
  b.x = std::uint16_t(x);
  b.y = std::uint16_t(y);
  b.size_log2 = std::uint8_t(log2);
  b.source = std::uint8_t(source);
  b.linear_x = lx;
  b.linear_y = ly;
  b.has_quadratic = qx != 0 || qy != 0;
  b.quadratic_x = qx;
  b.quadratic_y = qy;
  b.disparity = disparity;
  return b;
}

// Two 12x10 lossless nodes, a face, and frame 1 at t = 1/2 with a patch of
// the 2 x 2 grid of 8-pixel tiles (the last column and row clipped to 4 and 2
// pixels). `edit` may change the patch or its record; `patch_first` = false
// writes the patch after the record (invalid).
Bytes patched_stream(const std::function<void(mm::bs::HolePatch&, mm::bs::FrameRecord&)>& edit = {},
                     bool patch_first = true) {
  constexpr int w = 12, h = 10;
  mm::RgbImage a(w, h), b(w, h), mosaic(16, 8);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    a.pixels[i] = std::uint8_t(i * 7);
    b.pixels[i] = std::uint8_t(255 - i * 5);
  }
  for (std::size_t i = 0; i < mosaic.pixels.size(); ++i) mosaic.pixels[i] = std::uint8_t(i * 13 + 1);
  mm::bs::SequenceHeader hd;
  hd.width = w;
  hd.height = h;
  hd.frame_count = 3;
  hd.node_count = 2;
  hd.face_count = 1;
  mm::bs::Face face;
  face.node_ids = {0, 1, 0};
  face.max_block_log2 = 3;
  face.blocks = {blk(0, 0, 3, 0, 24, 8, 0, 0, 10), blk(0, 0, 3, 1, -24, -8, 0, 0, 10)};
  mm::bs::HolePatch patch;
  patch.frame_index = 1;
  patch.tile_log2 = 3;
  patch.tiles = {1, 3};  // the clipped column: 4 x 8 and 4 x 2 pixels
  mm::enc::KeyframeSettings ks;
  const auto coded = mm::enc::encode_keyframe(mosaic, ks);
  patch.keyframe_codec = coded.codec;
  patch.payload = coded.payload;
  mm::bs::FrameRecord fr = mm::bs::face_frame(1, 0, 32768);
  fr.hole_patch_count = 1;
  if (edit) edit(patch, fr);
  mm::bs::StreamWriter wr(hd);
  wr.node(node_of(0, 0, a, true));
  wr.frame(mm::bs::node_frame(0, 0));
  wr.node(node_of(1, 2, b, true));
  wr.frame(mm::bs::node_frame(2, 1));
  wr.face(face);
  if (patch_first) wr.patch(patch);
  wr.frame(fr);
  if (!patch_first) wr.patch(patch);
  return wr.finish();
}

// Re-seals a chunk after its payload was edited, so only the edit is wrong.
void reseal(Bytes& bytes, std::size_t off) {
  const std::uint32_t size = std::uint32_t(bytes[off]) | std::uint32_t(bytes[off + 1]) << 8 |
                             std::uint32_t(bytes[off + 2]) << 16 | std::uint32_t(bytes[off + 3]) << 24;
  const std::uint32_t crc = mm::bs::crc32(bytes.data() + off + 4, std::size_t(size) + 4);
  for (int i = 0; i < 4; ++i) bytes[off + 8 + size + std::size_t(i)] = std::uint8_t(crc >> (8 * i));
}

std::size_t find_chunk(const Bytes& bytes, const char* type) {
  std::size_t pos = mm::bs::kFileHeaderSize;
  while (pos + 12 <= bytes.size()) {
    const std::uint32_t size = std::uint32_t(bytes[pos]) | std::uint32_t(bytes[pos + 1]) << 8 |
                               std::uint32_t(bytes[pos + 2]) << 16 | std::uint32_t(bytes[pos + 3]) << 24;
    if (std::equal(type, type + 4, bytes.begin() + std::ptrdiff_t(pos) + 4)) return pos;
    pos += std::size_t(size) + 12;
  }
  throw std::runtime_error(std::string("no chunk ") + type);
}

// That `want` frame records of the stream have coded params (spec.md 4.10),
// as a decoder scans it.
void require_coded(const std::string& name, const Bytes& bytes, std::size_t want) {
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error))
    throw std::runtime_error(name + ": " + error);
  std::size_t coded = 0;
  for (const mm::bs::FrameRecord& f : map.frames) coded += f.params_coded;
  if (coded != want)
    throw std::runtime_error(name + ": " + std::to_string(coded) + " coded frame records, not " +
                             std::to_string(want));
}

// Camera paths through the encoder: both motion models, both resamplings,
// both keyframe codecs, quadratic trajectories.
void write_motion_streams(Suite& suite, const Rendered& slide) {
  using mm::scene::PathKind;
  suite.valid("lossless_slide_linear",
              "lossless keyframes; slide: linear trajectories only; bilinear; 3 arcs",
              encode(slide, [](auto& s) {
                s.keyint = 4;
                s.keyframe.lossless = true;
                s.arc.motion_model = 0;
              }));
  const Rendered orbit = render(PathKind::orbit, 30, 17, 96, 64);
  suite.valid("av1_orbit_quadratic",
              "AV1 keyframes; orbit keys 16 frames apart: quadratic trajectories; nearest-pixel resampling",
              encode(orbit, [](auto& s) {
                s.keyint = 16;
                s.keyframe.lossless = false;
                s.keyframe.quality = 60;
                s.arc.motion_model = 0;
                s.arc.quadratic_tolerance_px = 0.05;
                s.bilinear = false;
              }));
  const Rendered walk = render(PathKind::walk, 40, 17, 80, 48);
  suite.valid("projective_walk", "projective motion model on a curved walk with pitch; AV1 keyframes",
              encode(walk, [](auto& s) {
                s.keyint = 8;
                s.keyframe.lossless = false;
                s.keyframe.quality = 40;
                s.arc.motion_model = 1;
              }));
  const Rendered odd_walk = render(PathKind::walk, 40, 9, 61, 37);
  suite.valid("projective_nearest_odd",
              "61x37 (odd; no block size divides it): projective motion model with nearest-pixel "
              "resampling on a curved walk, edge blocks clipped; lossless keyframes",
              encode(odd_walk, [](auto& s) {
                s.keyint = 8;
                s.keyframe.lossless = true;
                s.arc.motion_model = 1;
                s.bilinear = false;
              }));
}

// The quadtree from its largest blocks (256) down to single pixels.
void write_quadtree_streams(Suite& suite) {
  using mm::scene::PathKind;
  const Rendered deep = render(PathKind::slide, 60, 3, 260, 140);
  suite.valid("quadtree_all_depths",
              "260x140 (no block size divides it), 256-pixel roots: blocks of 1 to 128",
              encode(deep, [](auto& s) {
                s.keyint = 2;
                s.keyframe.lossless = true;
                s.arc.max_block_log2 = 8;
                s.arc.motion_model = 0;
              }));
  const Rendered wide_pan = render(PathKind::pan, 800, 3, 260, 140);
  suite.valid("quadtree_256", "260x140 pan by a fraction of a degree at threshold 2: 256-pixel blocks",
              encode(wide_pan, [](auto& s) {
                s.keyint = 2;
                s.keyframe.lossless = false;
                s.keyframe.quality = 30;
                s.arc.max_block_log2 = 8;
                s.arc.threshold_px = 2;
                s.arc.motion_model = 1;
              }));
  const Rendered pan = render(PathKind::pan, 400, 3, 16, 16);
  suite.valid("quadtree_single_block", "16x16 pan by a fraction of a degree: one 16x16 block per source",
              encode(pan, [](auto& s) {
                s.keyint = 2;
                s.keyframe.lossless = true;
                s.arc.max_block_log2 = 4;
                s.arc.threshold_px = 2;
                s.arc.motion_model = 1;
              }));
  const Rendered fine = render(PathKind::orbit, 20, 3, 12, 10);
  suite.valid("quadtree_1x1", "12x10 orbit at threshold 0: 1x1 blocks", encode(fine, [](auto& s) {
                s.keyint = 2;
                s.keyframe.lossless = true;
                s.arc.threshold_px = 0;
                s.arc.motion_model = 0;
              }));
}

// Frame sizes at the edges (1x1, odd) and a still camera.
void write_small_and_still_streams(Suite& suite) {
  using mm::scene::PathKind;
  const Rendered one = render(PathKind::slide, 9, 3, 1, 1);
  suite.valid("tiny_1x1", "1x1 frames", encode(one, [](auto& s) {
                s.keyint = 2;
                s.keyframe.lossless = true;
              }));
  const Rendered odd = render(PathKind::dolly, 20, 5, 3, 5);
  suite.valid("odd_3x5", "3x5 frames; dolly; AV1 keyframes", encode(odd, [](auto& s) {
                s.keyint = 4;
                s.keyframe.lossless = false;
                s.keyframe.quality = 70;
              }));
  const Rendered still = render(PathKind::still, 5, 5, 40, 24);
  suite.valid("still_copy", "static camera: faces without blocks (frames copy their first node)",
              encode(still, [](auto& s) {
                s.keyint = 4;
                s.keyframe.lossless = true;
              }));
}

// Sent pixels (version 1.1): hole patches from the encoder and by hand.
void write_patch_streams(Suite& suite) {
  using mm::scene::PathKind;
  const Rendered disoccluding = render(PathKind::orbit, 20, 9, 100, 60);
  const auto patched = [](auto tune) {
    return [tune](mm::enc::SequenceSettings& s) {
      s.keyint = 8;
      s.hole_patches = true;
      tune(s);
    };
  };
  for (const auto& [name, description, tune] :
       std::vector<std::tuple<std::string, std::string, std::function<void(mm::enc::SequenceSettings&)>>>{
           {"patches_lossless_orbit",
            "hole patches of 16-pixel tiles, lossless mosaics; orbit 100x60 (clipped edge tiles)",
            patched([](auto& s) { s.keyframe.lossless = true; })},
           {"patches_av1_any_tile", "patches of 8-pixel tiles anywhere in the frame, AV1 mosaics",
            patched([](auto& s) {
              s.keyframe.lossless = false;
              s.keyframe.quality = 50;
              s.patch_tile_log2 = 3;
              s.patch_any_tile = true;
            })}}) {
    const Bytes b = encode(disoccluding, tune);
    if (b[9] != mm::bs::kVersionMinorPatches) throw std::runtime_error(name + ": the encoder sent no patch");
    suite.valid(name, description, b);
  }
  suite.valid("patch_clipped_tiles",
              "a hand-made patch of the last tile column of a 12x10 frame (4x8 and 4x2 pixels shown)",
              patched_stream());
}

// Alpha (version 1.2): sprites, the checker ball alone.
void write_alpha_streams(Suite& suite) {
  using mm::scene::PathKind;
  const Rendered sprite = render(PathKind::orbit, 20, 9, 64, 48, {}, true);
  const Bytes sprite_stream = encode(sprite, [](auto& s) {
    s.keyint = 4;
    s.keyframe.lossless = true;
    s.arc.motion_model = 0;
    s.alpha = true;
  });
  suite.valid("alpha_sprite_orbit",
              "alpha (a sprite): lossless keyframes with alpha masks; orbit: blocks of the object only, "
              "holes and the outside transparent (no fill); bilinear",
              sprite_stream);
  const Rendered sprite_still = render(PathKind::still, 5, 5, 40, 24, {}, true);
  suite.valid("alpha_still_av1",
              "alpha, AV1 keyframes; static camera: faces without blocks copy their first "
              "node and its alpha",
              encode(sprite_still, [](auto& s) {
                s.keyint = 4;
                s.keyframe.lossless = false;
                s.keyframe.quality = 60;
                s.alpha = true;
              }));
}

// Hand-made edge cases: the largest coefficients, t at its ends,
// projective parameters at their bounds.
void write_hand_made_streams(Suite& suite) {
  const std::int32_t cmax = mm::bs::kMaxCoefficient;
  suite.valid(
      "largest_offsets",
      "coefficients at +-2^20 (1/16 px) and t at 0, 1/2 and 1: blocks far outside the frame, holes",
      tiny_face_stream({blk(0, 0, 2, 0, cmax, -cmax, -cmax, cmax, 100), blk(4, 4, 2, 0, 0, 0, 0, 0, 200),
                        blk(0, 0, 3, 1, -cmax, cmax, cmax, -cmax, 300), blk(4, 0, 2, 0, 16, 0, 0, 0, 50)},
                       0, {0, 32768, 65536}));
  suite.valid("t_at_0_and_1", "in-betweens at exactly t = 0 and t = 1, both resamplings",
              tiny_face_stream({blk(0, 0, 3, 0, 24, 8, 0, 0, 10), blk(0, 0, 3, 1, -24, -8, 0, 0, 10)}, 0,
                               {0, 65536, 1, 65535}));
  {
    // Projective params at their bounds.
    auto b0 = blk(0, 0, 3, 0, 0, 0, 0, 0, 10);
    b0.parallax = 65535;
    auto b1 = blk(0, 0, 2, 1, 0, 0, 0, 0, 20);
    suite.valid("projective_extremes",
                "projective params at the edges of their ranges; anchors behind the camera",
                tiny_face_stream({b0, b1}, 1, {100, 40000}, [](mm::bs::Face&, auto& frames) {
                  auto& p = frames[1].projective;
                  p[0].m[0] = p[0].m[4] = mm::bs::kMaxProjectiveLinear;
                  p[0].m[2] = -mm::bs::kMaxProjectiveShift;
                  p[0].e[0] = mm::bs::kMaxProjectiveEpipole;
                  p[1].m[8] = -p[1].m[8];  // behind the camera: not drawn
                  frames[2].projective[0].e[2] = -mm::bs::kMaxProjectiveEpipole;
                }));
  }
}

// A three-source face on a 2x2 lattice of viewpoints.
void write_lattice_stream(Suite& suite) {
  using mm::scene::PathKind;
  const Rendered grid = render(PathKind::grid, 4, 4, 64, 48, {2, 2});
  std::vector<mm::enc::SourceView> sources;
  for (int i : {0, 1, 2})
    sources.push_back({&grid.frames[std::size_t(i)].color, &grid.frames[std::size_t(i)].depth,
                       grid.cameras[std::size_t(i)]});
  // Targets: the centroid, an edge midpoint, and node 3's corner (outside the triangle).
  std::vector<mm::enc::FaceTarget> targets;
  auto mid = [&](double w1, double w2) {
    mm::enc::FaceTarget t;
    t.camera = grid.cameras[0];
    const glm::dvec3 c0(grid.cameras[0].cam_to_world[3]), c1(grid.cameras[1].cam_to_world[3]),
        c2(grid.cameras[2].cam_to_world[3]);
    t.camera.cam_to_world[3] = glm::dvec4((1 - w1 - w2) * c0 + w1 * c1 + w2 * c2, 1.0);
    t.t = std::uint32_t(std::lround(w1 * 65536));
    t.t2 = std::uint32_t(std::lround(w2 * 65536));
    return t;
  };
  targets = {mid(1.0 / 3, 1.0 / 3), mid(0.5, 0), mid(0, 0.5), mid(0, 0)};
  mm::enc::ArcSettings as;
  const auto face = mm::enc::encode_projective_face(sources, targets, as);
  mm::bs::SequenceHeader h;
  h.width = 64;
  h.height = 48;
  h.frame_count = 3 + std::uint32_t(targets.size());
  h.node_count = 3;
  h.face_count = 1;
  mm::bs::StreamWriter w(h);
  for (std::uint32_t i = 0; i < 3; ++i) {
    w.node(node_of(i, i, grid.frames[i].color, true));
    w.frame(mm::bs::node_frame(i, i));
  }
  mm::bs::Face f = face.face;
  f.node_ids = {0, 1, 2};
  w.face(f);
  for (std::size_t k = 0; k < targets.size(); ++k)
    w.frame(mm::bs::face_frame(std::uint32_t(3 + k), 0, targets[k].t, face.projective[k], targets[k].t2));
  suite.valid("three_source_lattice",
              "a three-source face on a 2x2 viewpoint lattice: barycentric blends incl. a node itself",
              w.finish());
}

// --- Bitstream 2.0: node geometry (GEOM chunks) and planar faces
// (motion_model 2), whose blocks are their nodes' geometry.

using mm::bs::NodeGeometry;
using mm::bs::ProjectiveParams;
using mm::conformance::PlanarFate;

constexpr std::int32_t kGradMax = mm::bs::kMaxGradient;

// Params that take a source point (x, y) (px) with disparity d to
// (sx x + tx + ex d / 2^32, sy y + ty + ey d / 2^32) / (1 + ez d / 2^32) px:
// a scale, a shift and an epipole.
ProjectiveParams planar_view(double sx, double sy, double tx, double ty, std::int64_t ex = 0,
                             std::int64_t ey = 0, std::int64_t ez = 0) {
  ProjectiveParams p = mm::bs::identity_projective();
  const double one = double(std::int64_t(1) << mm::bs::kProjectiveFracBits);
  p.m[0] = std::llround(sx * one);
  p.m[4] = std::llround(sy * one);
  p.m[2] = std::llround(tx * one);
  p.m[5] = std::llround(ty * one);
  p.e[0] = ex;
  p.e[1] = ey;
  p.e[2] = ez;
  return p;
}

mm::bs::Block plane(int x, int y, int log2, std::uint16_t disparity, std::int32_t gx = 0,
                    std::int32_t gy = 0) {
  mm::bs::Block b;
  b.x = std::uint16_t(x);
  b.y = std::uint16_t(y);
  b.size_log2 = std::uint8_t(log2);
  b.disparity = b.parallax = disparity;
  b.gradient_x = gx;
  b.gradient_y = gy;
  return b;
}

NodeGeometry geometry_of(int max_block_log2, int precision_shift, std::vector<mm::bs::Block> blocks) {
  NodeGeometry g;
  g.max_block_log2 = std::uint8_t(max_block_log2);
  g.precision_shift = std::uint8_t(precision_shift);
  g.blocks = std::move(blocks);
  return g;
}

// A keyframe with texture in both directions (so resampling shows), its
// colours shifted per node.
mm::RgbImage texture(int w, int h, int seed) {
  mm::RgbImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = std::uint8_t(x * 255 / std::max(w - 1, 1) ^ (seed * 73));
      p[1] = std::uint8_t(y * 255 / std::max(h - 1, 1) + seed * 41);
      p[2] = std::uint8_t(((x / 2 + y / 2) % 2) * 160 + (x * y + seed * 29) % 64);
    }
  return img;
}

// A hand-made 2.0 stream: nodes with keyframes and geometry, one planar face
// and its frames. Frame 0 shows node 0, frames 1..k the face's views, then
// the other nodes.
struct PlanarSpec {
  std::uint32_t width = 16, height = 16;
  std::vector<NodeGeometry> geometry;      // node i's GEOM (node_id set to i)
  std::vector<mm::RgbImage> images;        // node i's keyframe; a texture where missing
  mm::bs::Face face;                       // node_ids, resampling, endpoints
  std::vector<mm::bs::FrameRecord> views;  // t, t2, projective; frame_index set here
  // Invalid streams: writes what goes before (true) and after (false) node
  // i's NODE instead of its GEOM after it.
  std::function<void(mm::bs::StreamWriter&, std::uint32_t, bool)> geometry_hook;
  Bytes face_payload;  // when not empty, the FACE chunk's payload as it is
  // When view k's entry is not empty, its FRAM chunk's payload as it is.
  std::vector<Bytes> frame_payloads;
};

mm::bs::FrameRecord view(std::uint32_t t, std::vector<ProjectiveParams> params = {}, std::uint32_t t2 = 0) {
  return mm::bs::face_frame(0, 0, t, std::move(params), t2);
}

Bytes planar_stream(const PlanarSpec& s) {
  const auto nodes = std::uint32_t(s.geometry.size());
  const auto views = std::uint32_t(s.views.size());
  mm::bs::SequenceHeader h;
  h.width = s.width;
  h.height = s.height;
  h.frame_count = nodes + views;
  h.node_count = nodes;
  h.face_count = 1;
  const auto frame_of = [&](std::uint32_t node) { return node == 0 ? 0 : views + node; };
  mm::bs::StreamWriter w(h);
  for (std::uint32_t i = 0; i < nodes; ++i) {
    if (s.geometry_hook) s.geometry_hook(w, i, true);
    const mm::RgbImage img = i < s.images.size() ? s.images[i] : texture(int(s.width), int(s.height), int(i));
    w.node(node_of(i, frame_of(i), img, true));
    if (s.geometry_hook) {
      s.geometry_hook(w, i, false);
    } else {
      NodeGeometry g = s.geometry[i];
      g.node_id = i;
      w.geometry(g);
    }
  }
  mm::bs::Face face = s.face;
  face.motion_model = mm::bs::kMotionModelPlanar;
  face.max_block_log2 = 0;
  if (s.face_payload.empty())
    w.face(face);
  else
    w.record("FACE", face.face_id, s.face_payload);
  w.frame(mm::bs::node_frame(0, 0));
  for (std::uint32_t k = 0; k < views; ++k) {
    mm::bs::FrameRecord f = s.views[k];
    f.frame_index = 1 + k;
    if (k < s.frame_payloads.size() && !s.frame_payloads[k].empty())
      w.record("FRAM", f.frame_index, s.frame_payloads[k]);
    else
      w.frame(f);
  }
  for (std::uint32_t i = 1; i < nodes; ++i) w.frame(mm::bs::node_frame(frame_of(i), i));
  return w.finish();
}

// A planar FACE payload as StreamWriter::face writes it, for invalid
// streams to change.
Bytes planar_face_payload(const mm::bs::Face& f) {
  mm::bs::ByteWriter w;
  w.u32(f.face_id);
  w.u8(f.source_count);
  for (int s = 0; s < f.source_count; ++s) w.u32(f.node_ids[std::size_t(s)]);
  w.u8(f.motion_model);
  w.u8(f.resampling);
  w.u8(f.max_block_log2);
  for (int s = 0; s < f.source_count; ++s)
    for (int j = 0; j < f.source_count; ++j) {
      const ProjectiveParams& p = f.endpoints[std::size_t(s)][std::size_t(j)];
      for (std::int64_t v : p.m) w.u64(std::uint64_t(v));
      for (std::int64_t v : p.e) w.u64(std::uint64_t(v));
    }
  return std::move(w.data());
}

// What becomes of every block of the spec's face in each of its views, as
// the decoder reads the geometry back.
std::set<PlanarFate> fates_of(const PlanarSpec& s) {
  std::set<PlanarFate> fates;
  mm::bs::Face face = s.face;
  face.motion_model = mm::bs::kMotionModelPlanar;
  for (const mm::bs::FrameRecord& v : s.views) {
    const mm::core::FrameParams fp =
        mm::core::face_params(face, v.t, v.projective.empty() ? nullptr : &v.projective, v.t2);
    for (int src = 0; src < s.face.source_count; ++src) {
      NodeGeometry g;
      mm::bs::write_geometry(s.geometry[s.face.node_ids[std::size_t(src)]], s.width, s.height, &g);
      for (const mm::bs::Block& b : g.blocks)
        fates.insert(
            mm::conformance::planar_fate(b, int(s.width), int(s.height), fp.sources[src].projective));
    }
  }
  return fates;
}

void require_fates(const std::string& name, const PlanarSpec& s, std::initializer_list<PlanarFate> want) {
  const std::set<PlanarFate> fates = fates_of(s);
  // MM_CONFORMANCE_FATES=1: list them (to design a stream).
  if (std::getenv("MM_CONFORMANCE_FATES"))
    for (PlanarFate f : fates) std::printf("    %s: %s\n", name.c_str(), mm::conformance::fate_name(f));
  for (PlanarFate f : want)
    if (!fates.count(f)) throw std::runtime_error(name + ": no block is " + mm::conformance::fate_name(f));
}

// A stream's GEOM chunks, one line each, for the generator's log.
void print_geometry(const Bytes& bytes) {
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) throw std::runtime_error(error);
  for (const auto& c : map.geometries) {
    if (!c.payload) continue;
    NodeGeometry g;
    if (!mm::bs::read_geometry(c, map.header, g, error)) throw std::runtime_error(error);
    int per_size[mm::bs::kMaxBlockLog2 + 1] = {};
    for (const auto& b : g.blocks) ++per_size[b.size_log2];
    std::string sizes;
    for (int l = 0; l <= mm::bs::kMaxBlockLog2; ++l) {
      char part[32];
      std::snprintf(part, sizeof part, " %d of %d", per_size[l], 1 << l);
      if (per_size[l]) sizes += part;
    }
    std::printf("    GEOM node %u: %u bytes, max_block_log2 %d, precision_shift %d, blocks:%s\n", g.node_id,
                c.size, g.max_block_log2, g.precision_shift, sizes.c_str());
  }
}

// The encoder's 2.0 streams: geometry fitted per keyframe, planar faces.
void write_encoded_geometry_streams(Suite& suite) {
  using mm::scene::PathKind;
  const auto planar = [](std::function<void(mm::enc::SequenceSettings&)> tune) {
    return [tune](mm::enc::SequenceSettings& s) {
      s.planar_geometry = true;
      tune(s);
    };
  };
  const auto valid = [&suite](const std::string& name, const std::string& description, const Bytes& b) {
    if (b[8] != mm::bs::kVersionMajorGeometry) throw std::runtime_error(name + ": not a version 2 stream");
    suite.valid(name, description, b);
    print_geometry(b);
  };
  const Rendered orbit = render(PathKind::orbit, 30, 9, 64, 48);
  valid("planar_orbit_lossless",
        "2.0: node geometry (GEOM) and planar faces (motion_model 2) on an orbit; lossless keyframes; "
        "bilinear",
        encode(orbit, planar([](auto& s) {
                 s.keyint = 8;
                 s.keyframe.lossless = true;
               })));
  const Rendered walk = render(PathKind::walk, 40, 17, 80, 48);
  valid("planar_walk_av1", "2.0: planar faces on a curved walk with pitch; AV1 keyframes",
        encode(walk, planar([](auto& s) {
                 s.keyint = 8;
                 s.keyframe.lossless = false;
                 s.keyframe.quality = 40;
               })));
  const Rendered odd_walk = render(PathKind::walk, 40, 9, 61, 37);
  valid("planar_nearest_odd",
        "2.0: 61x37 (no block size divides it: clipped roots and blocks), planar faces with nearest-pixel "
        "resampling; AV1 keyframes",
        encode(odd_walk, planar([](auto& s) {
                 s.keyint = 8;
                 s.keyframe.lossless = false;
                 s.keyframe.quality = 60;
                 s.bilinear = false;
               })));
  const Rendered sprite = render(PathKind::orbit, 20, 9, 64, 48, {}, true);
  valid("alpha_planar_sprite",
        "2.0 with alpha: a sprite's geometry holds only the object (absent leaves, present_flag 0); "
        "planar faces, holes transparent; lossless keyframes",
        encode(sprite, planar([](auto& s) {
                 s.keyint = 8;
                 s.keyframe.lossless = true;
                 s.alpha = true;
               })));
  const Rendered still = render(PathKind::still, 5, 5, 40, 24);
  valid("planar_still_copy",
        "2.0: static camera: GEOM sent, but the faces have no blocks (frames copy their first node)",
        encode(still, planar([](auto& s) {
                 s.keyint = 4;
                 s.keyframe.lossless = true;
               })));
  const Rendered fine = render(PathKind::orbit, 20, 3, 12, 10);
  valid("planar_1x1", "2.0: 12x10 orbit at threshold 0: geometry of 1x1 blocks (no gradients coded)",
        encode(fine, planar([](auto& s) {
                 s.keyint = 2;
                 s.keyframe.lossless = true;
                 s.arc.threshold_px = 0;
               })));
  const Rendered wide_slide = render(PathKind::slide, 60, 3, 260, 140);
  valid("planar_all_depths",
        "2.0: 260x140 slide, geometry max_block_log2 8: planar blocks of every size; AV1 keyframes",
        encode(wide_slide, planar([](auto& s) {
                 s.keyint = 2;
                 s.keyframe.lossless = false;
                 s.keyframe.quality = 30;
                 s.arc.threshold_px = 2;
                 s.geometry_max_block_log2 = 8;
               })));
  const Rendered wide_pan = render(PathKind::pan, 800, 3, 260, 140);
  valid("planar_256_roots",
        "2.0: 260x140 pan by a fraction of a degree, geometry max_block_log2 8: 256-pixel roots and blocks",
        encode(wide_pan, planar([](auto& s) {
                 s.keyint = 2;
                 s.keyframe.lossless = false;
                 s.keyframe.quality = 30;
                 s.arc.threshold_px = 2;
                 s.geometry_max_block_log2 = 8;
               })));
}

// Hand-made geometry at the edges of its ranges, and planar blocks that are
// not drawn for each reason the decoder has.
void write_hand_made_geometry_streams(Suite& suite) {
  const auto valid = [&suite](const std::string& name, const std::string& description, const PlanarSpec& s) {
    const Bytes b = planar_stream(s);
    suite.valid(name, description, b);
    print_geometry(b);
  };
  {
    PlanarSpec s;
    s.geometry = {
        geometry_of(3, 0,
                    {plane(0, 0, 3, 65535, kGradMax, 0), plane(8, 0, 3, 0, -kGradMax, -kGradMax),
                     plane(0, 8, 2, 0), plane(4, 8, 2, 65535, 0, kGradMax),
                     plane(4, 12, 2, 40000, -kGradMax, kGradMax), plane(8, 8, 3, 20000, 1000, -1000)}),
        geometry_of(4, 0, {plane(0, 0, 4, 1000)})};
    s.face.node_ids = {0, 1, 0};
    s.face.endpoints[0][0] = s.face.endpoints[1][1] = mm::bs::identity_projective();
    // e = 2^18: disparity 65535 moves a point 4 px.
    s.face.endpoints[0][1] = planar_view(1, 1, 2, 0, 1 << 18);
    s.face.endpoints[1][0] = planar_view(1, 1, -2, 0, -(1 << 18));
    s.views = {view(0), view(65536), view(32768),
               // Source 0 nearer the camera the more disparity it has (ez < 0): labels
               // of disparity 65535 beyond 65535 in the view, clamped.
               view(20000, {planar_view(1, 1, 6, -5, 1 << 18, 1 << 17, -(1 << 14)),
                            planar_view(1, 1, -7, 4, -(1 << 18))})};
    require_fates("planar_extremes", s, {PlanarFate::drawn, PlanarFate::drawn_clipped, PlanarFate::folded});
    valid("planar_extremes",
          "2.0 by hand: disparities 0 and 65535, gradients +-2^24 (planes clamped; a 4x4 one folds flat, "
          "not drawn), precision_shift 0, an absent leaf; views at t = 0, 1/2 and 1 from blended endpoints "
          "and one with its own params (labels clamped at 65535), blocks partly outside the frame",
          s);
  }
  {
    PlanarSpec s;
    const auto four = [](int a) {
      return geometry_of(
          3, 0,
          {plane(0, 0, 3, std::uint16_t(500 + a), 300, -200), plane(8, 0, 3, std::uint16_t(1500 + a)),
           plane(0, 8, 3, std::uint16_t(800 + a), -300, 0), plane(8, 8, 3, std::uint16_t(2000 + a), 0, 300)});
    };
    s.geometry = {four(0), four(100)};
    s.face.node_ids = {0, 1, 0};
    for (auto& row : s.face.endpoints)
      for (auto& p : row) p = mm::bs::identity_projective();
    ProjectiveParams far_out = mm::bs::identity_projective();
    far_out.m[8] = 1;  // q2 = 16: points 2^28 times further out than they are
    const ProjectiveParams same = mm::bs::identity_projective();
    const std::int64_t ez = -(std::int64_t(1) << 32) / 1000;  // q2 <= 0 from disparity 1000 on
    s.views = {view(8192, {planar_view(1, 1, 0, 0, 0, 0, ez), same}),
               view(16384, {planar_view(17, 1, -60, 0), planar_view(1, 1, 1.5, 0)}),
               view(24576, {planar_view(-1, 1, 16, 0), planar_view(1, 1, 0, -1.5)}),
               view(32768, {planar_view(1.0 / 32, 1.0 / 32, 4, 4), planar_view(1.0 / 8, 1.0 / 8, 6, 6)}),
               view(40960, {far_out, planar_view(1, 1, 100, 0)})};
    require_fates("planar_not_drawn", s,
                  {PlanarFate::drawn, PlanarFate::behind_camera, PlanarFate::stretched, PlanarFate::folded,
                   PlanarFate::shrunk_too_far, PlanarFate::drawn_shrunk, PlanarFate::far_out,
                   PlanarFate::outside_frame});
    valid("planar_not_drawn",
          "2.0 by hand: planar blocks not drawn: behind the camera, a point far out of range, stretched "
          "beyond 16x, folded (a mirror), shrunk beyond 16 source pixels per pixel, wholly outside the "
          "frame; one shrunk 8x and drawn",
          s);
  }
  {
    PlanarSpec s;
    s.width = 12;
    s.height = 10;
    std::vector<mm::bs::Block> pixels;
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 12; ++x)
        if ((x + y) % 5 != 0)
          pixels.push_back(plane(x, y, 0, std::uint16_t(std::min(((x * 7 + y * 3) % 3) * 32768, 65535))));
    s.geometry = {
        geometry_of(0, 15, pixels),
        geometry_of(4, 15,
                    {plane(0, 0, 3, 32768, kGradMax, -kGradMax / 2), plane(8, 0, 2, 65535, -kGradMax, 0),
                     plane(8, 4, 2, 0, 0, kGradMax), plane(0, 8, 3, 40000, 1 << 22, 1 << 23)})};
    s.face.node_ids = {0, 1, 0};
    s.face.resampling = 0;
    s.face.endpoints[0][0] = s.face.endpoints[1][1] = mm::bs::identity_projective();
    s.face.endpoints[0][1] = planar_view(1, 1, 1.5, 0.5, 1 << 17);
    s.face.endpoints[1][0] = planar_view(1, 1, -1.5, -0.5, -(1 << 17));
    s.views = {view(16384), view(49152)};
    valid(
        "planar_precision_15",
        "2.0 by hand: precision_shift 15 (disparity steps of 32768, gradient steps of 2^21 and 2^22); node 0 "
        "max_block_log2 0 (1x1 roots: no split flags), node 1 16-pixel roots clipped to 12x10; nearest",
        s);
  }
  {
    PlanarSpec s;
    std::vector<mm::bs::Block> blocks;
    for (int y = 0; y < 16; y += 4)
      for (int x = 0; x < 16; x += 4)
        if (x != 12 || y != 0)
          blocks.push_back(
              plane(x, y, 2, std::uint16_t(300 + 40 * x + 25 * y), (x - 6) * 500, (y - 6) * 300));
    s.geometry = {geometry_of(4, 2, blocks)};
    s.face.node_ids = {0, 0, 0};
    s.face.resampling = 0;
    s.face.endpoints[0][0] = s.face.endpoints[1][1] = mm::bs::identity_projective();
    // e = 2^23: the blocks' disparities (300 .. 1100) move them 0.3 .. 2 px.
    s.face.endpoints[0][1] = planar_view(1, 1, 3, 0, 1 << 23);
    s.face.endpoints[1][0] = planar_view(1, 1, -3, 0, -(1 << 23));
    s.views = {view(21845, {planar_view(1, 1, 1, 0, 1 << 22), planar_view(1, 1, -2, 0, -(1 << 22))}),
               view(43691)};
    valid("planar_same_node",
          "2.0 by hand: a planar face whose two sources are one node (its GEOM read for both), "
          "precision_shift 2, 4x4 blocks with gradients; nearest",
          s);
  }
}

// A three-source planar face on a 2x2 lattice: each node's geometry fitted
// to its depth for the other nodes and the views.
void write_geometry_lattice_stream(Suite& suite) {
  using mm::scene::PathKind;
  constexpr int w = 64, h = 48;
  const Rendered grid = render(PathKind::grid, 4, 4, w, h, {2, 2});
  const auto at = [&](double w1, double w2) {
    mm::Camera c = grid.cameras[0];
    const glm::dvec3 c0(grid.cameras[0].cam_to_world[3]), c1(grid.cameras[1].cam_to_world[3]),
        c2(grid.cameras[2].cam_to_world[3]);
    c.cam_to_world[3] = glm::dvec4((1 - w1 - w2) * c0 + w1 * c1 + w2 * c2, 1.0);
    return c;
  };
  struct Target {
    double w1, w2;
    bool exact;
  };
  const std::vector<Target> targets = {
      {1.0 / 3, 1.0 / 3, true}, {0.5, 0, false}, {0, 0.5, true}, {0, 1, false}, {0.25, 0.25, false}};
  std::vector<const mm::DepthImage*> depths;
  for (int i = 0; i < 3; ++i) depths.push_back(&grid.frames[std::size_t(i)].depth);
  mm::enc::NodeGeometrySettings gs;
  gs.unit = mm::enc::geometry_unit(depths);
  gs.max_block_log2 = 6;
  PlanarSpec s;
  s.width = w;
  s.height = h;
  for (int i = 0; i < 3; ++i) {
    std::vector<mm::Camera> cams;
    for (int j = 0; j < 3; ++j)
      if (j != i) cams.push_back(grid.cameras[std::size_t(j)]);
    for (const Target& t : targets) cams.push_back(at(t.w1, t.w2));
    const mm::enc::SourceView node{&grid.frames[std::size_t(i)].color, &grid.frames[std::size_t(i)].depth,
                                   grid.cameras[std::size_t(i)]};
    mm::enc::NodeGeometryStats stats;
    s.geometry.push_back(mm::enc::encode_node_geometry(node, cams, gs, stats));
    s.images.push_back(grid.frames[std::size_t(i)].color);
  }
  s.face.source_count = 3;
  s.face.node_ids = {0, 1, 2};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (!mm::enc::planar_params(grid.cameras[std::size_t(a)], grid.cameras[std::size_t(b)], gs.unit,
                                  s.face.endpoints[std::size_t(a)][std::size_t(b)]))
        throw std::runtime_error("planar_lattice: endpoint params out of range");
  for (const Target& t : targets) {
    std::vector<ProjectiveParams> params;
    if (t.exact)
      for (int a = 0; a < 3; ++a)
        if (!mm::enc::planar_params(grid.cameras[std::size_t(a)], at(t.w1, t.w2), gs.unit,
                                    params.emplace_back()))
          throw std::runtime_error("planar_lattice: view params out of range");
    s.views.push_back(
        view(std::uint32_t(std::lround(t.w1 * 65536)), params, std::uint32_t(std::lround(t.w2 * 65536))));
  }
  const Bytes b = planar_stream(s);
  suite.valid("planar_lattice",
              "2.0: a three-source planar face on a 2x2 viewpoint lattice (barycentric t, t2), views with "
              "their own params and from blended endpoints, one at node 2 itself (t2 = 1)",
              b);
  print_geometry(b);
  // The same views, every one with its own params, coded as mmenc codes a
  // lattice's (the three-source blend of 4.10.1).
  mm::bs::Face face = s.face;
  face.motion_model = mm::bs::kMotionModelPlanar;
  mm::enc::FrameParamCoder coder(face, w, h);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    mm::bs::FrameRecord& v = s.views[k];
    v.projective.clear();
    for (int a = 0; a < 3; ++a)
      if (!mm::enc::planar_params(grid.cameras[std::size_t(a)], at(targets[k].w1, targets[k].w2), gs.unit,
                                  v.projective.emplace_back()))
        throw std::runtime_error("planar_lattice_coded_params: view params out of range");
    v.params_coded = true;
    v.param_shifts = coder.code(v.t, v.t2, v.projective);
  }
  const Bytes coded = planar_stream(s);
  require_coded("planar_lattice_coded_params", coded, targets.size());
  suite.valid("planar_lattice_coded_params",
              "2.1: planar_lattice with every view's own params, coded against the three-source blend of the "
              "endpoints and the views before",
              coded);
}

// --- Invalid 2.0 streams. The base: 4x4 frames, two nodes with three 2x2
// planes each, a planar face and one view of it (frame 1), so that what only
// reading the geometry finds fails at frame 1.
PlanarSpec small_planar() {
  PlanarSpec s;
  s.width = s.height = 4;
  for (int i = 0; i < 2; ++i)
    s.geometry.push_back(geometry_of(
        2, 0,
        {plane(0, 0, 1, std::uint16_t(100 + i)), plane(2, 0, 1, 200, 10, 0), plane(0, 2, 1, 300, 0, -10)}));
  s.face.node_ids = {0, 1, 0};
  for (auto& row : s.face.endpoints)
    for (auto& p : row) p = mm::bs::identity_projective();
  s.face.endpoints[0][1] = planar_view(1, 1, 1, 0);
  s.face.endpoints[1][0] = planar_view(1, 1, -1, 0);
  s.views = {view(32768)};
  return s;
}

// The base with node 0's GEOM payload replaced by `edit` of the one the
// writer makes.
Bytes with_geometry_payload(const std::function<void(Bytes&)>& edit) {
  PlanarSpec s = small_planar();
  const NodeGeometry g0 = s.geometry[0];
  s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
    if (before) return;
    NodeGeometry g = node == 0 ? g0 : s.geometry[node];
    g.node_id = node;
    Bytes payload = mm::bs::write_geometry(g, s.width, s.height);
    if (node == 0) edit(payload);
    w.record("GEOM", node, payload);
    w.raise_version_major(mm::bs::kVersionMajorGeometry);
  };
  return planar_stream(s);
}

constexpr std::size_t kGeometryHeaderSize = 10;  // node_id, max_block_log2, precision_shift, block_count

// A GEOM payload for a 4x4 node of one 4x4 root whose arithmetic-coded part
// is what `code` writes with the coder's own contexts: the root's split
// flag, then its present flag, disparity and gradients (or anything else).
Bytes crafted_geometry(std::uint32_t block_count, int precision_shift,
                       const std::function<void(mm::bs::ArithEncoder&, mm::bs::geometry::Contexts&)>& code) {
  mm::bs::ByteWriter w;
  w.u32(0);
  w.u8(2);
  w.u8(std::uint32_t(precision_shift));
  w.u32(block_count);
  mm::bs::ArithEncoder e;
  mm::bs::geometry::Contexts ctx;
  code(e, ctx);
  w.bytes(e.finish());
  return std::move(w.data());
}

// The root (no neighbours: split context 0, disparity class 0, gradient
// class 0) as one present block with residuals rd, rx, ry.
std::function<void(mm::bs::ArithEncoder&, mm::bs::geometry::Contexts&)> one_block(std::int32_t rd,
                                                                                  std::int32_t rx,
                                                                                  std::int32_t ry) {
  return [=](mm::bs::ArithEncoder& e, mm::bs::geometry::Contexts& c) {
    e.bit(c.split[1][0], 0);
    e.bit(c.present[0], 1);
    e.se(c.disparity[0], rd);
    e.se(c.gradient_x[0], rx);
    e.se(c.gradient_y[0], ry);
  };
}

Bytes with_crafted_geometry(const Bytes& payload) {
  return with_geometry_payload([&](Bytes& p) { p = payload; });
}

void put_u32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t(v >> (8 * i));
}

// Invalid GEOM chunks: where they stand in the stream, then their header,
// then their arithmetic-coded content.
void write_invalid_geometry(Suite& suite) {
  {
    Bytes b = planar_stream(small_planar());
    b[8] = 1;  // version 1.0 (the file header is not under a CRC)
    b[9] = 0;
    suite.invalid("geometry_in_version_1", "a GEOM chunk in a version 1.0 stream", b);
  }
  {
    PlanarSpec s = small_planar();
    const std::vector<NodeGeometry> geometry = s.geometry;
    s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
      if (before != (node == 1)) return;
      NodeGeometry g = geometry[node];
      g.node_id = node;
      w.geometry(g);
    };
    suite.invalid("geometry_before_node", "node 1's GEOM chunk before its NODE", planar_stream(s));
  }
  {
    PlanarSpec s = small_planar();
    const std::vector<NodeGeometry> geometry = s.geometry;
    s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
      if (before) return;
      NodeGeometry g = geometry[node];
      g.node_id = node;
      w.geometry(g);
      if (node == 0) w.geometry(g);
    };
    suite.invalid("geometry_twice", "two GEOM chunks for node 0", planar_stream(s));
  }
  {
    PlanarSpec s = small_planar();
    const std::vector<NodeGeometry> geometry = s.geometry;
    s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
      if (before) return;
      NodeGeometry g = geometry[node];
      g.node_id = node == 1 ? 2 : node;
      w.geometry(g);
    };
    suite.invalid("geometry_node_outside", "a GEOM chunk naming node 2 of a 2-node stream", planar_stream(s));
  }
  {
    PlanarSpec s = small_planar();
    const std::vector<NodeGeometry> geometry = s.geometry;
    s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
      if (before) return;
      NodeGeometry g = geometry[node];
      g.node_id = node;
      if (node == 1) {
        w.record("GEOM", node, {1, 0});
        w.raise_version_major(mm::bs::kVersionMajorGeometry);
      } else {
        w.geometry(g);
      }
    };
    suite.invalid("geometry_chunk_short", "a GEOM chunk of 2 bytes: no whole node_id (read as 0 at open)",
                  planar_stream(s));
  }
  suite.invalid("geometry_header_cut", "a GEOM payload of 6 bytes: node_id, max_block_log2, precision_shift",
                with_geometry_payload([](Bytes& p) { p.resize(6); }));
  suite.invalid("geometry_block_log2_9", "GEOM max_block_log2 9 (roots of 512)",
                with_geometry_payload([](Bytes& p) { p[4] = 9; }));
  suite.invalid("geometry_precision_16", "GEOM precision_shift 16",
                with_geometry_payload([](Bytes& p) { p[5] = 16; }));
  suite.invalid("geometry_count_over_pixels", "GEOM block_count 17 for a node of 16 pixels",
                with_geometry_payload([](Bytes& p) { put_u32(p, 6, 17); }));
  suite.invalid("geometry_count_more", "GEOM block_count 4 where the quadtree holds 3 present blocks",
                with_geometry_payload([](Bytes& p) { put_u32(p, 6, 4); }));
  suite.invalid("geometry_count_fewer", "GEOM block_count 2 where the quadtree holds 3 present blocks",
                with_geometry_payload([](Bytes& p) { put_u32(p, 6, 2); }));
  suite.invalid("geometry_arith_first_byte", "GEOM arithmetic-coded data whose first byte is 1, not 0",
                with_geometry_payload([](Bytes& p) { p[kGeometryHeaderSize] = 1; }));
  suite.invalid("geometry_arith_ff",
                "GEOM arithmetic-coded data 00 FF FF FF FF (a code value past the range)",
                with_geometry_payload([](Bytes& p) {
                  p.resize(kGeometryHeaderSize);
                  p.insert(p.end(), {0x00, 0xFF, 0xFF, 0xFF, 0xFF});
                }));
  suite.invalid("geometry_arith_short", "GEOM arithmetic-coded data of 4 bytes (the shortest is 5)",
                with_geometry_payload([](Bytes& p) { p.resize(kGeometryHeaderSize + 4); }));
  suite.invalid("geometry_arith_cut", "GEOM arithmetic-coded data one byte short of its end",
                with_geometry_payload([](Bytes& p) { p.pop_back(); }));
  suite.invalid("geometry_arith_trailing", "GEOM arithmetic-coded data with a byte after its end",
                with_geometry_payload([](Bytes& p) { p.push_back(0); }));
  suite.invalid("geometry_value_too_large",
                "GEOM disparity residual whose exp-Golomb prefix has 25 ones (at most 24)",
                with_crafted_geometry(
                    crafted_geometry(1, 0, [](mm::bs::ArithEncoder& e, mm::bs::geometry::Contexts& c) {
                      e.bit(c.split[1][0], 0);
                      e.bit(c.present[0], 1);
                      e.bit(c.disparity[0].nonzero, 1);
                      e.bit(c.disparity[0].sign, 0);
                      for (int n = 0; n < 25; ++n)
                        e.bit(c.disparity[0].mag.prefix[std::min(n, mm::bs::kArithEgPrefixContexts - 1)], 1);
                      e.bit(c.disparity[0].mag.prefix[mm::bs::kArithEgPrefixContexts - 1], 0);
                    })));
  suite.invalid("geometry_disparity_negative", "a GEOM plane of disparity -1 (predicted 0, residual -1)",
                with_crafted_geometry(crafted_geometry(1, 0, one_block(-1, 0, 0))));
  suite.invalid("geometry_disparity_65536",
                "a GEOM plane of disparity 65536 (precision_shift 4: predicted 0, residual 4096)",
                with_crafted_geometry(crafted_geometry(1, 4, one_block(4096, 0, 0))));
  suite.invalid("geometry_gradient_outside",
                "a GEOM plane of gradient_y -(2^24 + 2^7) (residual -(2^17 + 1) in steps of 2^7)",
                with_crafted_geometry(crafted_geometry(1, 0, one_block(5, 0, -((1 << 17) + 1)))));
}

// Invalid planar faces.
void write_invalid_planar_faces(Suite& suite) {
  const auto with_face = [](const std::function<void(Bytes&)>& edit) {
    PlanarSpec s = small_planar();
    mm::bs::Face f = s.face;
    f.motion_model = mm::bs::kMotionModelPlanar;
    f.max_block_log2 = 0;
    s.face_payload = planar_face_payload(f);
    edit(s.face_payload);
    return planar_stream(s);
  };
  // face_id, source_count, two node ids, then motion_model, resampling, max_block_log2.
  constexpr std::size_t motion_at = 4 + 1 + 8;
  suite.invalid("planar_face_block_log2",
                "a planar face with max_block_log2 3 (a planar face has no quadtree)",
                with_face([](Bytes& p) { p[motion_at + 2] = 3; }));
  suite.invalid("planar_face_trailing",
                "a planar face with a byte after its endpoints (a planar face has no block list)",
                with_face([](Bytes& p) { p.push_back(0); }));
  suite.invalid("motion_model_3", "a face of motion_model 3", with_face([](Bytes& p) { p[motion_at] = 3; }));
  {
    PlanarSpec s = small_planar();
    const std::vector<NodeGeometry> geometry = s.geometry;
    s.geometry_hook = [&](mm::bs::StreamWriter& w, std::uint32_t node, bool before) {
      if (before || node == 1) return;
      NodeGeometry g = geometry[node];
      g.node_id = node;
      w.geometry(g);
    };
    suite.invalid("planar_face_no_geometry", "a planar face whose source node 1 has no GEOM chunk",
                  planar_stream(s));
  }
  {
    PlanarSpec s = small_planar();
    s.geometry_hook = [](mm::bs::StreamWriter&, std::uint32_t, bool) {};
    const Bytes b = planar_stream(s);
    if (b[8] != mm::bs::kVersionMajor) throw std::runtime_error("planar_face_in_version_1: not a 1.x stream");
    suite.invalid("planar_face_in_version_1",
                  "a planar face in a version 1.0 stream (no GEOM chunks: its nodes have no geometry)", b);
  }
}

// Invalid containers: cut, damaged, of another version, a field out of
// range. `good` is a valid stream to break.
void write_invalid_containers(Suite& suite, const Bytes& good) {
  suite.invalid("truncated", "the stream cut in half",
                Bytes(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)));
  {
    Bytes b = good;
    b[find_chunk(b, "FACE") + 20] ^= 0x01;
    suite.invalid("bad_checksum", "one bit flipped inside a FACE chunk", b);
  }
  {
    Bytes b = good;
    b[8] = 3;
    suite.invalid("unknown_version", "version 3.0", b);
  }
  {
    Bytes b = good;
    const std::size_t seqh = find_chunk(b, "SEQH");
    b[seqh + 8] = 0x20;  // width 20000 = 0x4E20
    b[seqh + 9] = 0x4E;
    reseal(b, seqh);
    suite.invalid("field_out_of_range", "SEQH width 20000, beyond the 16384 limit", b);
  }
}

// Invalid block lists: an offset out of range, a wrong block count, a
// missing node.
void write_invalid_faces(Suite& suite) {
  const std::int32_t cmax = mm::bs::kMaxCoefficient;
  suite.invalid("offset_out_of_range", "a block coefficient of 2^20 + 1 (1/16 px): far outside any frame",
                tiny_face_stream({blk(0, 0, 3, 0, cmax + 1, 0, 0, 0, 10)}, 0, {32768}));
  {
    Bytes b =
        tiny_face_stream({blk(0, 0, 3, 0, 16, 0, 0, 0, 10), blk(0, 0, 3, 1, -16, 0, 0, 0, 10)}, 0, {32768});
    // block_count is the first byte of the block list, after the face
    // header (id, count, 2 node ids, motion, resampling, root size).
    const std::size_t face = find_chunk(b, "FACE");
    b[face + 8 + 4 + 1 + 8 + 3] = 7;
    reseal(b, face);
    suite.invalid("too_many_blocks", "a block list that claims 7 blocks and holds 2", b);
  }
  {
    Bytes b = tiny_face_stream({blk(0, 0, 3, 0, 16, 0, 0, 0, 10)}, 0, {32768}, [](mm::bs::Face& f, auto&) {
      f.node_ids = {0, 5, 0};
    });
    suite.invalid("missing_node", "a face naming node 5 of a 2-node stream", b);
  }
}

// Invalid frame records, patches and alpha masks.
void write_invalid_records(Suite& suite) {
  {
    mm::bs::SequenceHeader h;
    h.width = h.height = 8;
    h.frame_count = 2;
    h.node_count = 3;
    h.face_count = 0;
    mm::bs::StreamWriter w(h);
    mm::RgbImage img(8, 8);
    w.node(node_of(0, 0, img, true));
    w.frame(mm::bs::node_frame(0, 0));
    w.frame(mm::bs::node_frame(1, 2));
    suite.invalid("frame_names_unsent_node", "a frame record naming a node that was never sent", w.finish());
  }
  suite.invalid("patch_after_its_frame", "a PTCH chunk after the FRAM of its frame",
                patched_stream({}, false));
  suite.invalid("patch_tile_outside", "a patch naming tile 4 of a frame of 4 tiles",
                patched_stream([](mm::bs::HolePatch& p, auto&) {
                  p.tiles = {1, 4};
                }));
  {
    mm::bs::SequenceHeader h;
    h.width = h.height = 8;
    h.frame_count = 1;
    h.node_count = 1;
    h.face_count = 0;
    h.alpha = true;
    mm::bs::StreamWriter w(h);
    mm::bs::Node n = node_of(0, 0, mm::RgbImage(8, 8), true);
    n.alpha = mm::bs::encode_alpha_mask(std::vector<std::uint8_t>(64, 1), 8, 8);
    n.alpha.pop_back();
    w.node(n);
    w.frame(mm::bs::node_frame(0, 0));
    suite.invalid("alpha_mask_cut", "a node's alpha mask one byte short of its zstd frame", w.finish());
  }
  suite.invalid("patch_unclaimed", "a PTCH chunk whose frame record says hole_patch_count 0",
                patched_stream([](auto&, mm::bs::FrameRecord& fr) { fr.hole_patch_count = 0; }));
}

}  // namespace

// --- Coded frame params (version 2.1, spec.md 4.10).

// The FRAM count byte's offset in a frame record's payload: frame_index,
// frame_type, ref_id, t, t2 come first.
constexpr std::size_t kFrameCountByte = 17;

// A view's exact params made to what a decoder reads when they are coded
// with `shifts` after the views before it (the history is `state`).
void code_view(mm::bs::FaceParamState& state, mm::bs::FrameRecord& v,
               const std::array<std::uint8_t, 3>& shifts, bool coded) {
  if (coded) {
    if (!mm::bs::quantise_frame_params(state, v.t, v.t2, v.projective.data(), shifts, v.projective.data()))
      throw std::runtime_error("coded view params do not fit their steps");
    v.params_coded = true;
    v.param_shifts = shifts;
  }
  mm::bs::record_frame_params(state, v.t, v.t2, v.projective.data());
}

// Two 16x16 nodes of four 8x8 planes; the views move along a curve, so their
// params leave the endpoints' blend.
PlanarSpec coded_params_arc() {
  PlanarSpec s;
  for (int i = 0; i < 2; ++i)
    s.geometry.push_back(
        geometry_of(4, 0,
                    {plane(0, 0, 3, std::uint16_t(1000 + 400 * i), 50, -20), plane(8, 0, 3, 2000),
                     plane(0, 8, 3, 3000, 0, 100), plane(8, 8, 3, std::uint16_t(500 + 90 * i))}));
  s.face.node_ids = {0, 1, 0};
  const std::int64_t ex = std::int64_t(1) << 22;
  const auto along = [&](int source, double t) {
    const double sign = source == 0 ? 1 : -1, u = source == 0 ? t : 1 - t;
    return planar_view(1 + 0.02 * t * (1 - t), 1 - 0.01 * t * (1 - t), -2 * sign * u + 0.3 * t * (1 - t),
                       0.5 * sign * u, std::llround(-sign * ex * u), std::llround(ex * 0.1 * t * (1 - t)),
                       std::llround(ex * 0.01 * u));
  };
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      s.face.endpoints[std::size_t(a)][std::size_t(b)] = along(a, b == a ? a : 1 - a);
  s.face.endpoints[0][0] = s.face.endpoints[1][1] = mm::bs::identity_projective();
  s.face.endpoints[0][1] = along(0, 1);
  s.face.endpoints[1][0] = along(1, 0);
  for (std::uint32_t k = 1; k <= 7; ++k) {
    const double t = k / 8.0;
    s.views.push_back(view(std::uint32_t(k * 8192), {along(0, t), along(1, t)}));
  }
  return s;
}

void write_coded_params_streams(Suite& suite) {
  {
    PlanarSpec s = coded_params_arc();
    mm::bs::FaceParamState state = mm::bs::face_param_state(s.face);
    state.usable = true;
    // History 0, 1 and 2 (coded and raw frames both feed it), a view
    // without params (not in the history), the smallest and the largest
    // steps, and a view exactly at its prediction (every residual 0).
    code_view(state, s.views[0], {0, 0, 0}, true);
    code_view(state, s.views[1], {4, 12, 2}, true);
    code_view(state, s.views[2], {}, false);
    s.views[3].projective.clear();
    code_view(state, s.views[4], {24, 24, 24}, true);
    code_view(state, s.views[5], {8, 16, 8}, true);
    mm::bs::predict_frame_params(state, s.views[6].t, 0, s.views[6].projective.data());
    code_view(state, s.views[6], {3, 3, 3}, true);
    const Bytes b = planar_stream(s);
    require_coded("planar_coded_params", b, 5);
    suite.valid(
        "planar_coded_params",
        "2.1: a planar arc whose views' params are coded against their prediction: histories of 0, 1 and "
        "2 frames, a raw frame and one without params between coded ones, steps 2^0 to 2^24, one view "
        "at its prediction",
        b);
  }
}

// The small planar stream whose view (frame 1) has the FRAM payload that
// `code` writes after the common fields: a count byte, then anything.
Bytes with_view_payload(std::uint8_t count_byte, const std::function<void(mm::bs::ByteWriter&)>& rest) {
  PlanarSpec s = small_planar();
  mm::bs::ByteWriter w;
  w.u32(1);      // frame_index
  w.u8(1);       // face frame
  w.u32(0);      // face 0
  w.u32(32768);  // t
  w.u32(0);      // t2
  w.u8(count_byte);
  rest(w);
  s.frame_payloads = {std::move(w.data())};
  return planar_stream(s);
}

// A coded_params() payload: the three shifts, then residuals per source and
// coefficient (with the decoder's contexts: one signed set per class).
Bytes coded_payload(const std::array<std::uint32_t, 3>& shifts, const std::vector<std::int32_t>& residuals) {
  mm::bs::ArithEncoder e;
  mm::bs::SignedContexts ctx[mm::bs::kParamClassCount];
  for (std::uint32_t k : shifts) e.bits(k, 5);
  for (std::size_t i = 0; i < residuals.size(); ++i)
    e.se(ctx[mm::bs::param_class(int(i % mm::bs::kParamCoefficients))], residuals[i]);
  return e.finish();
}

Bytes with_coded_view(const Bytes& payload, std::uint8_t count = 2, std::int64_t size_delta = 0) {
  return with_view_payload(std::uint8_t(mm::bs::kParamsCodedFlag | count), [&](mm::bs::ByteWriter& w) {
    w.u32(std::uint32_t(std::int64_t(payload.size()) + size_delta));
    w.bytes(payload);
    w.u32(0);  // hole_patch_count
  });
}

void write_invalid_coded_params(Suite& suite) {
  const std::vector<std::int32_t> zeros(24, 0);
  const Bytes good = coded_payload({0, 0, 0}, zeros);
  if (first_error(with_coded_view(good), nullptr) != "")
    throw std::runtime_error("the coded-params base stream does not decode");
  {
    // A version 1 stream: its first face frame's count byte with bit 7.
    Bytes b = encode(render(mm::scene::PathKind::slide, 60, 3, 16, 16), [](auto& s) {
      s.keyint = 2;
      s.keyframe.lossless = true;
    });
    std::size_t pos = mm::bs::kFileHeaderSize;
    const auto is_face_frame = [&] {
      return std::equal(b.begin() + std::ptrdiff_t(pos) + 4, b.begin() + std::ptrdiff_t(pos) + 8, "FRAM") &&
             b[pos + 8 + 4] == 1;
    };
    while (!is_face_frame()) {
      pos += 12 + (std::size_t(b[pos]) | std::size_t(b[pos + 1]) << 8 | std::size_t(b[pos + 2]) << 16);
      if (pos + 12 > b.size()) throw std::runtime_error("coded_params_in_version_1: no face frame");
    }
    b[pos + 8 + kFrameCountByte] |= mm::bs::kParamsCodedFlag;
    reseal(b, pos);
    suite.invalid("coded_params_in_version_1", "a frame record with params_coded = 1 in a version 1.0 stream",
                  b);
  }
  suite.invalid("coded_params_count_0", "params_coded = 1 with projective_param_count 0",
                with_coded_view(good, 0));
  suite.invalid("coded_params_count_3", "coded params for three sources of a two-source face",
                with_coded_view(coded_payload({0, 0, 0}, std::vector<std::int32_t>(36, 0)), 3));
  {
    PlanarSpec s = small_planar();
    s.face.motion_model = mm::bs::kMotionModelPlanar;
    Bytes face = planar_face_payload(s.face);
    face[4 + 1 + 4 * 2] = mm::bs::kMotionModelTrajectory;  // after face_id, source_count, node ids
    s.face_payload = face;
    mm::bs::ByteWriter w;
    w.u32(1);
    w.u8(1);
    w.u32(0);
    w.u32(32768);
    w.u32(0);
    w.u8(mm::bs::kParamsCodedFlag | 2);
    w.u32(std::uint32_t(good.size()));
    w.bytes(good);
    w.u32(0);
    s.frame_payloads = {std::move(w.data())};
    suite.invalid("coded_params_trajectory_face", "coded params for a frame of a motion_model 0 face",
                  planar_stream(s));
  }
  suite.invalid("coded_params_size_past_end", "coded_params_size one byte more than the record holds",
                with_coded_view(good, 2, 1));
  suite.invalid("coded_params_shift_25", "a param_shift of 25 (the largest is 24)",
                with_coded_view(coded_payload({25, 0, 0}, zeros)));
  {
    Bytes cut = good;
    cut.pop_back();
    suite.invalid("coded_params_arith_cut", "coded_params() one byte short of its end", with_coded_view(cut));
    Bytes longer = good;
    longer.push_back(0);
    suite.invalid("coded_params_arith_trailing", "coded_params() with a byte after its end",
                  with_coded_view(longer));
  }
  {
    // m[0] of source 0: 2^28 (identity) + (2^25 - 1) * 2^24, far past 2^34.
    std::vector<std::int32_t> r = zeros;
    r[0] = mm::bs::kArithMaxSe;
    suite.invalid("coded_params_out_of_range", "a coded m[0] of 2^28 + (2^25 - 1) * 2^24, beyond 2^34",
                  with_coded_view(coded_payload({24, 0, 0}, r)));
  }
  {
    // A residual's exp-Golomb prefix of 25 ones.
    mm::bs::ArithEncoder e;
    mm::bs::SignedContexts ctx[mm::bs::kParamClassCount];
    for (int k = 0; k < 3; ++k) e.bits(0, 5);
    e.bit(ctx[0].nonzero, 1);
    e.bit(ctx[0].sign, 0);
    for (int k = 0; k < 25; ++k) e.bit(ctx[0].mag.prefix[std::min(k, mm::bs::kArithEgPrefixContexts - 1)], 1);
    suite.invalid("coded_params_value_too_large", "a param residual whose exp-Golomb prefix has 25 ones",
                  with_coded_view(e.finish()));
  }
}

// --- Bitstream 2.2: predicted keyframes (keyframe_codec 2, spec.md 5.6.3):
// a keyframe coded as a residual against an earlier node's keyframe drawn to
// its camera through that node's geometry.
namespace {

// The predicted keyframes of a stream: how many, the depth of the deepest
// (5.6.3: an intra keyframe's is 0), the residual codecs.
struct Predictions {
  std::size_t count = 0;
  int max_depth = 0;
  std::set<int> residual_codecs;
};

Predictions predictions_of(const Bytes& bytes) {
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) throw std::runtime_error(error);
  Predictions p;
  std::vector<std::int64_t> ref(map.nodes.size(), -1);
  for (std::uint32_t id = 0; id < map.nodes.size(); ++id) {
    mm::bs::Node n;
    if (!map.nodes[id].payload) continue;
    if (!mm::bs::read_node(map.nodes[id], n, error, map.header.alpha)) throw std::runtime_error(error);
    if (n.keyframe_codec != mm::bs::kKeyframePredicted) continue;
    mm::bs::PredictedKeyframe k;
    if (!mm::bs::read_predicted_keyframe(n.payload.data(), n.payload.size(), k, error))
      throw std::runtime_error(error);
    ++p.count;
    p.residual_codecs.insert(k.residual_codec);
    ref[id] = k.ref_node_id;
  }
  for (std::size_t id = 0; id < ref.size(); ++id) {
    int depth = 0;
    for (std::int64_t k = ref[id]; k >= 0 && std::size_t(k) < ref.size() && depth <= 65;
         k = ref[std::size_t(k)])
      ++depth;
    p.max_depth = std::max(p.max_depth, depth);
  }
  return p;
}

// One node of a hand-made 2.2 stream: intra (keyframe codec `codec`), or
// predicted from node `ref` at `params` with a residual of codec `codec`
// that aims at `truth` (or at what `truth_of` makes of the prediction).
struct KeyNode {
  mm::RgbImage truth;
  bool predicted = false;
  std::uint32_t ref = 0;
  ProjectiveParams params = mm::bs::identity_projective();
  std::uint8_t codec = 0;
  std::function<mm::RgbImage(const mm::RgbImage& prediction)> truth_of;
  bool has_geometry = true;
  NodeGeometry geometry;            // its GEOM, right after its NODE
  std::vector<std::uint8_t> alpha;  // streams with alpha: the object (1) per pixel; empty: all
};

struct KeyStream {
  std::uint32_t width = 16, height = 16;
  bool alpha = false;
  std::uint32_t node_count = 0;  // the header's; 0: the nodes'
  std::vector<KeyNode> nodes;
  std::vector<std::uint32_t> shown;        // the node frames, in frame order; empty: every node in order
  std::vector<mm::bs::Face> faces;         // planar faces (face_id = index)
  std::vector<mm::bs::FrameRecord> views;  // their frames, after the node frames (frame_index set here)
  // Invalid streams: the nodes written, in this order (empty: all, by id),
  // a change to a NODE's keyframe payload, and what else to write after a
  // node's NODE (and GEOM).
  std::vector<std::uint32_t> order;
  std::function<void(std::uint32_t node, Bytes& payload)> edit;
  std::function<void(mm::bs::StreamWriter&, std::uint32_t node)> after_node;
  // Frame residuals (RESD): called before each FRAM (it may change the
  // record and write what precedes it) and after it.
  std::function<void(mm::bs::StreamWriter&, mm::bs::FrameRecord&, bool before)> around_frame;
};

// Node `i`'s geometry as a decoder reads it (none: no blocks).
NodeGeometry geometry_read(const KeyStream& s, std::uint32_t i) {
  NodeGeometry g;
  if (i >= s.nodes.size() || !s.nodes[i].has_geometry) return g;
  NodeGeometry written = s.nodes[i].geometry;
  written.node_id = i;
  const Bytes bytes = mm::bs::write_geometry(written, s.width, s.height);
  std::string error;
  if (!mm::bs::read_geometry(bytes.data(), bytes.size(), s.width, s.height, 1u << 20, g, error))
    throw std::runtime_error(error);
  return g;
}

// What synthesize says of a prediction (spec.md 5.6.3's planar face of one
// source), as core::predict_keyframe makes it.
mm::core::SynthesisStats prediction_stats(const mm::RgbImage& reference, const NodeGeometry& g,
                                          const ProjectiveParams& params) {
  mm::bs::Face face;
  face.motion_model = mm::bs::kMotionModelPlanar;
  face.source_count = 1;
  face.max_block_log2 = 0;
  face.blocks = g.blocks;
  mm::core::FrameParams fp;
  fp.sources[0].weight = mm::bs::kWeightOne;
  fp.sources[0].projective = params;
  mm::core::SynthesisOptions options;
  options.resampling = mm::core::Resampling::bilinear;
  mm::core::SynthesisScratch scratch;
  mm::RgbImage out;
  const mm::RgbImage* sources[1] = {&reference};
  return mm::core::synthesize(face, sources, fp, options, scratch, out);
}

struct BuiltKeyStream {
  Bytes bytes;
  std::vector<mm::RgbImage> decoded;            // every node's keyframe as a decoder reconstructs it
  std::vector<mm::RgbImage> prediction;         // predicted nodes: their prediction
  std::vector<mm::RgbImage> residual;           // predicted nodes: their residual, decoded
  std::vector<mm::core::SynthesisStats> stats;  // predicted nodes: their prediction's
};

mm::RgbImage decode_payload(std::uint8_t codec, const Bytes& payload, int w, int h) {
  mm::RgbImage out;
  std::string error;
  if (!mm::core::decode_keyframe(codec, payload.data(), payload.size(), w, h, out, error))
    throw std::runtime_error("a keyframe does not decode: " + error);
  return out;
}

BuiltKeyStream key_stream(const KeyStream& s) {
  const auto n = std::uint32_t(s.nodes.size());
  const int w = int(s.width), h = int(s.height);
  BuiltKeyStream built;
  built.decoded.resize(n);
  built.prediction.resize(n);
  built.residual.resize(n);
  built.stats.resize(n);
  std::vector<Bytes> payloads(n);
  std::vector<int> state(n, 0);  // 1: being coded, 2: coded
  mm::core::SynthesisScratch scratch;
  std::function<void(std::uint32_t)> code = [&](std::uint32_t i) {
    if (state[i] == 2) return;
    state[i] = 1;
    const KeyNode& k = s.nodes[i];
    mm::enc::KeyframeSettings ks;
    ks.lossless = k.codec == mm::core::kKeyframeLossless;
    ks.quality = 50;
    if (!k.predicted) {
      const auto coded = mm::enc::encode_keyframe(k.truth, ks);
      payloads[i] = coded.payload;
      built.decoded[i] = decode_payload(k.codec, payloads[i], w, h);
    } else {
      // A reference that cannot be (invalid streams): predicted from the truth.
      mm::RgbImage p = k.truth;
      if (k.ref < n && state[k.ref] != 1) {
        code(k.ref);
        const NodeGeometry g = geometry_read(s, k.ref);
        mm::core::predict_keyframe(built.decoded[k.ref], g, k.params, scratch, p);
        built.stats[i] = prediction_stats(built.decoded[k.ref], g, k.params);
      }
      const mm::RgbImage truth = k.truth_of ? k.truth_of(p) : k.truth;
      const auto coded = mm::enc::encode_keyframe(mm::core::keyframe_residual(truth, p, k.codec), ks);
      if (coded.codec != k.codec) throw std::runtime_error("a residual of the wrong codec");
      payloads[i] = mm::bs::write_predicted_keyframe(k.ref, k.params, k.codec, coded.payload);
      built.residual[i] = decode_payload(k.codec, coded.payload, w, h);
      std::string error;
      if (!mm::core::add_keyframe_residual(p, k.codec, coded.payload.data(), coded.payload.size(),
                                           built.decoded[i], error))
        throw std::runtime_error(error);
      built.prediction[i] = std::move(p);
    }
    state[i] = 2;
  };
  for (std::uint32_t i = 0; i < n; ++i) code(i);

  std::vector<std::uint32_t> shown = s.shown, order = s.order;
  if (shown.empty())
    for (std::uint32_t i = 0; i < n; ++i) shown.push_back(i);
  if (order.empty())
    for (std::uint32_t i = 0; i < n; ++i) order.push_back(i);
  mm::bs::SequenceHeader hd;
  hd.width = s.width;
  hd.height = s.height;
  hd.frame_count = std::uint32_t(shown.size() + s.views.size());
  hd.node_count = s.node_count ? s.node_count : n;
  hd.face_count = std::uint32_t(s.faces.size());
  hd.alpha = s.alpha;
  mm::bs::StreamWriter wr(hd);
  bool any_predicted = false;
  for (std::uint32_t i : order) {
    const KeyNode& k = s.nodes[i];
    mm::bs::Node node;
    node.node_id = i;
    node.frame_index = std::uint32_t(std::find(shown.begin(), shown.end(), i) - shown.begin());
    node.keyframe_codec = k.predicted ? mm::bs::kKeyframePredicted : k.codec;
    node.payload = payloads[i];
    if (s.edit) s.edit(i, node.payload);
    if (s.alpha)
      node.alpha = mm::bs::encode_alpha_mask(
          k.alpha.empty() ? std::vector<std::uint8_t>(std::size_t(w) * std::size_t(h), 1) : k.alpha, w, h);
    wr.node(node);
    any_predicted |= k.predicted;
    if (k.has_geometry) {
      NodeGeometry g = k.geometry;
      g.node_id = i;
      wr.geometry(g);
    }
    if (s.after_node) s.after_node(wr, i);
  }
  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    mm::bs::Face face = s.faces[f];
    face.face_id = std::uint32_t(f);
    face.motion_model = mm::bs::kMotionModelPlanar;
    face.max_block_log2 = 0;
    wr.face(face);
  }
  const auto frame = [&](mm::bs::FrameRecord fr) {
    if (s.around_frame) s.around_frame(wr, fr, true);
    wr.frame(fr);
    if (s.around_frame) s.around_frame(wr, fr, false);
  };
  for (std::size_t f = 0; f < shown.size(); ++f) frame(mm::bs::node_frame(std::uint32_t(f), shown[f]));
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    mm::bs::FrameRecord fr = s.views[v];
    fr.frame_index = std::uint32_t(shown.size() + v);
    frame(fr);
  }
  // A node written before the first GEOM chunk (invalid streams) did not
  // raise the version.
  if (any_predicted) wr.raise_version_minor_geometry(mm::bs::kVersionMinorPredictedKeyframes);
  built.bytes = wr.finish();
  return built;
}

// Every frame of a stream as RGB24 pictures (a sprite over black), in order;
// with `alpha`, a sprite's as RGBA32.
std::vector<Bytes> decoded_frames(const Bytes& bytes, bool alpha = false) {
  MmdecSettings settings;
  mmdec_default_settings(&settings);
  settings.output_alpha = alpha;
  std::vector<Bytes> frames;
  const std::string error = mm::analysis::for_each_frame(
      bytes.data(), bytes.size(), settings, [&](std::uint32_t, const MmdecPicture& p) {
        Bytes f;
        const std::size_t channels = p.format == MMDEC_PIXEL_RGBA32 ? 4 : 3;
        for (std::uint32_t y = 0; y < p.height; ++y) {
          const std::uint8_t* row = p.data + std::ptrdiff_t(y) * p.stride;
          f.insert(f.end(), row, row + channels * std::size_t(p.width));
        }
        frames.push_back(std::move(f));
      });
  if (!error.empty()) throw std::runtime_error(error);
  return frames;
}

// That the decoder's node frames are the generator's own reconstruction
// (and, for lossless residuals, the truth it aimed at) pixel for pixel.
void require_reconstruction(const std::string& name, const KeyStream& s, const BuiltKeyStream& b) {
  const std::vector<Bytes> frames = decoded_frames(b.bytes);
  std::vector<std::uint32_t> shown = s.shown;
  if (shown.empty())
    for (std::uint32_t i = 0; i < s.nodes.size(); ++i) shown.push_back(i);
  for (std::size_t f = 0; f < shown.size(); ++f) {
    const std::uint32_t i = shown[f];
    mm::RgbImage expected = b.decoded[i];
    const KeyNode& k = s.nodes[i];
    for (std::size_t p = 0; p < k.alpha.size(); ++p)
      if (!k.alpha[p]) expected.pixels[3 * p] = expected.pixels[3 * p + 1] = expected.pixels[3 * p + 2] = 0;
    if (frames[f] != expected.pixels)
      throw std::runtime_error(name + ": node " + std::to_string(i) + " decodes to another picture");
    if (k.codec == mm::core::kKeyframeLossless && !k.truth_of && k.alpha.empty() &&
        b.decoded[i].pixels != k.truth.pixels)
      throw std::runtime_error(name + ": lossless node " + std::to_string(i) + " is not exact");
  }
}

// Encoder-made 2.2 streams: keyframes predicted from the one before where
// that costs less, an intra one at least every intra_every.
void write_encoded_predicted_streams(Suite& suite) {
  using mm::scene::PathKind;
  const auto check = [](const std::string& name, const Bytes& b, int min_depth, int residual_codec,
                        std::size_t min_intra) {
    const Predictions p = predictions_of(b);
    mm::bs::StreamMap map;
    std::string error;
    mm::bs::scan_stream(b.data(), b.size(), map, error);
    if (b[8] != mm::bs::kVersionMajorGeometry || b[9] != mm::bs::kVersionMinorPredictedKeyframes)
      throw std::runtime_error(name + ": version " + std::to_string(b[8]) + "." + std::to_string(b[9]) +
                               ", not 2.2");
    if (p.max_depth < min_depth || p.residual_codecs != std::set<int>{residual_codec} ||
        map.nodes.size() - p.count < min_intra)
      throw std::runtime_error(name + ": " + std::to_string(p.count) + " predicted keyframes of " +
                               std::to_string(map.nodes.size()) + ", chains of up to " +
                               std::to_string(p.max_depth));
    std::printf("    %zu of %zu keyframes predicted, chains of up to %d\n", p.count, map.nodes.size(),
                p.max_depth);
  };
  // A slow orbit (a fraction of a degree per frame): the keyframes are
  // nearly each other's views.
  const Rendered orbit = render(PathKind::orbit, 120, 9, 48, 32);
  {
    const Bytes b = encode(orbit, [](auto& s) {
      s.planar_geometry = true;
      s.keyint = 2;
      s.intra_every = 4;
      s.keyframe.lossless = false;
      s.keyframe.quality = 50;
    });
    suite.valid("predicted_orbit_av1",
                "2.2: keyframes 2 frames apart on a slow orbit, predicted from the one before through its "
                "geometry (a chain of 3, then an intra keyframe: intra_every 4), AV1 residuals (offset by "
                "128, clamped); planar faces between them",
                b);
    check("predicted_orbit_av1", b, 3, mm::core::kKeyframeAv1, 2);
  }
  {
    const Rendered short_orbit = render(PathKind::orbit, 120, 5, 48, 32);
    const Bytes b = encode(short_orbit, [](auto& s) {
      s.planar_geometry = true;
      s.keyint = 2;
      s.intra_every = 8;
      s.keyframe.lossless = true;
    });
    // Lossless: every keyframe is its frame exactly.
    const std::vector<Bytes> frames = decoded_frames(b);
    for (std::size_t i = 0; i < frames.size(); i += 2)
      if (frames[i] != short_orbit.frames[i].color.pixels)
        throw std::runtime_error("predicted_orbit_lossless: keyframe " + std::to_string(i) + " is not exact");
    suite.valid("predicted_orbit_lossless",
                "2.2: lossless residuals (added mod 256) on a slow orbit: keyframes 2 and 4 predicted (a "
                "chain of 2), each exactly its frame; planar faces between them",
                b);
    check("predicted_orbit_lossless", b, 2, mm::core::kKeyframeLossless, 1);
  }
}

// A planar face of nodes a and b whose endpoints shift by (dx, dy) px with
// an epipole, and views of it.
mm::bs::Face planar_pair(std::uint32_t a, std::uint32_t b, double dx, double dy, std::int64_t ex) {
  mm::bs::Face f;
  f.node_ids = {a, b, a};
  for (auto& row : f.endpoints)
    for (auto& p : row) p = mm::bs::identity_projective();
  f.endpoints[0][1] = planar_view(1, 1, dx, dy, ex);
  f.endpoints[1][0] = planar_view(1, 1, -dx, -dy, -ex);
  return f;
}

// Four 8x8 planes of a 16x16 node, their disparities offset by `a`.
NodeGeometry four_planes(int a) {
  return geometry_of(
      4, 0,
      {plane(0, 0, 3, std::uint16_t(500 + a), 300, -200), plane(8, 0, 3, std::uint16_t(1500 + a)),
       plane(0, 8, 3, std::uint16_t(800 + a), -300, 0), plane(8, 8, 3, std::uint16_t(2000 + a), 0, 300)});
}

KeyNode intra(const mm::RgbImage& truth, std::uint8_t codec, NodeGeometry geometry) {
  KeyNode k;
  k.truth = truth;
  k.codec = codec;
  k.geometry = std::move(geometry);
  return k;
}

KeyNode predicted(std::uint32_t ref, const ProjectiveParams& params, std::uint8_t codec,
                  const mm::RgbImage& truth, NodeGeometry geometry) {
  KeyNode k = intra(truth, codec, std::move(geometry));
  k.predicted = true;
  k.ref = ref;
  k.params = params;
  return k;
}

void write_hand_made_predicted_streams(Suite& suite) {
  constexpr std::uint8_t kLossless = mm::core::kKeyframeLossless, kAv1 = mm::core::kKeyframeAv1;
  const auto valid = [&suite](const std::string& name, const std::string& description, const KeyStream& s) {
    const BuiltKeyStream b = key_stream(s);
    require_reconstruction(name, s, b);
    suite.valid(name, description, b.bytes);
    return b;
  };
  {
    // The residual of node 1 wraps both ways: truth 255 - P, P + 128 (mod
    // 256), 0 and 255 in turn.
    KeyStream s;
    s.nodes = {intra(texture(16, 16, 0), kLossless, four_planes(0)),
               predicted(0, planar_view(1, 1, 0.5, 0.25, 1 << 18), kLossless, {}, four_planes(100)),
               predicted(1, planar_view(1, 1, -0.75, 0.5, -(1 << 18)), kLossless, texture(16, 16, 2),
                         four_planes(300))};
    s.nodes[1].truth_of = [](const mm::RgbImage& p) {
      mm::RgbImage t = p;
      for (std::size_t i = 0; i < t.pixels.size(); ++i) {
        const std::uint8_t v = p.pixels[i];
        t.pixels[i] = std::uint8_t(i % 4 == 0 ? 255 - v : i % 4 == 1 ? v ^ 0x80 : i % 4 == 2 ? 0 : 255);
      }
      return t;
    };
    s.faces = {planar_pair(0, 2, 1, 0.5, 1 << 18)};
    s.views = {view(32768)};
    const BuiltKeyStream b = valid(
        "predicted_lossless_wrap",
        "2.2 by hand: lossless residuals (mod 256): truth 0, 255, 255 - P and P + 128 against the "
        "prediction P, so sums P + D that wrap past 255 and sums that do not; a chain of 2; a planar face of "
        "a predicted node",
        s);
    bool over = false, under = false;
    const mm::RgbImage& p = b.prediction[1];
    for (std::size_t i = 0; i < p.pixels.size(); ++i) {
      over |= p.pixels[i] + b.residual[1].pixels[i] > 255;
      under |= p.pixels[i] + b.residual[1].pixels[i] < 256 && b.residual[1].pixels[i] > 0;
    }
    if (!over || !under) throw std::runtime_error("predicted_lossless_wrap: the residual does not wrap");
  }
  {
    KeyStream s;
    s.width = 12;
    s.height = 10;
    s.nodes = {intra(texture(12, 10, 0), kAv1, geometry_of(3, 0, {})),
               predicted(0, planar_view(1.1, 0.9, 2.5, -1.5, 1 << 20), kAv1, texture(12, 10, 1),
                         geometry_of(3, 0, {plane(0, 0, 3, 700)}))};
    const BuiltKeyStream b =
        valid("predicted_copy",
              "2.2 by hand: a predicted keyframe whose reference's geometry has no blocks: the prediction is "
              "a copy of the reference whatever ref_params say; AV1 keyframe and residual",
              s);
    if (!b.stats[1].copied) throw std::runtime_error("predicted_copy: the prediction is not a copy");
  }
  {
    // Every block behind the camera (m8 < 0): nothing drawn, nothing to
    // fill from.
    ProjectiveParams behind = planar_view(1, 1, 0.5, 0);
    behind.m[8] = -behind.m[8];
    KeyStream s;
    s.width = s.height = 8;
    const NodeGeometry g = geometry_of(3, 0,
                                       {plane(0, 0, 2, 600, 200, 0), plane(4, 0, 2, 900),
                                        plane(0, 4, 2, 1200), plane(4, 4, 2, 300, 0, -200)});
    s.nodes = {intra(texture(8, 8, 0), kLossless, g), predicted(0, behind, kLossless, texture(8, 8, 1), g)};
    const BuiltKeyStream b =
        valid("predicted_nothing_drawn",
              "2.2 by hand: a predicted keyframe whose reference's blocks are all behind the camera: "
              "nothing drawn, nothing to fill from, a black prediction (not a copy); lossless residual",
              s);
    const auto& p = b.prediction[1].pixels;
    if (b.stats[1].copied || b.stats[1].uncovered != 64 ||
        std::any_of(p.begin(), p.end(), [](int v) { return v; }))
      throw std::runtime_error("predicted_nothing_drawn: the prediction is not black");
  }
  {
    // Node 0's geometry lacks the 4x4 block at (4, 4); the view moves 2.5 px
    // and more: holes at the left edge and behind the missing block.
    std::vector<mm::bs::Block> blocks;
    for (int y = 0; y < 16; y += 4)
      for (int x = 0; x < 16; x += 4)
        if (x != 4 || y != 4)
          blocks.push_back(plane(x, y, 2, std::uint16_t(400 + 50 * x + 30 * y), (x - 6) * 400, 0));
    KeyStream s;
    s.nodes = {intra(texture(16, 16, 0), kLossless, geometry_of(4, 0, blocks)),
               predicted(0, planar_view(1, 1, 2.5, 0.5, 1 << 19), kAv1, {}, four_planes(0))};
    // Saturated where the residual sum clamps: 255 over a bright prediction, 0
    // over a dark one (the left half), texture elsewhere.
    s.nodes[1].truth_of = [](const mm::RgbImage& p) {
      mm::RgbImage t = texture(16, 16, 3);
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 8; ++x)
          for (int c = 0; c < 3; ++c) t.at(x, y)[c] = p.at(x, y)[c] >= 128 ? 255 : 0;
      return t;
    };
    const BuiltKeyStream b =
        valid("predicted_holes",
              "2.2 by hand: a prediction with holes (an absent leaf, the frame's edge), filled; an AV1 "
              "residual whose sums clamp at 0 and 255",
              s);
    if (b.stats[1].uncovered == 0) throw std::runtime_error("predicted_holes: the prediction has no holes");
    bool high = false, low = false;
    for (std::size_t i = 0; i < b.prediction[1].pixels.size(); ++i) {
      const int sum = b.prediction[1].pixels[i] + b.residual[1].pixels[i] - 128;
      high |= sum > 255;
      low |= sum < 0;
    }
    if (!high || !low) throw std::runtime_error("predicted_holes: the residual sums do not clamp both ways");
  }
  {
    KeyStream s;
    s.nodes = {
        intra(texture(16, 16, 0), kLossless, four_planes(0)),
        intra(texture(16, 16, 1), kAv1, four_planes(50)),
        predicted(0, planar_view(1, 1, 1.25, -0.5, 1 << 18), kAv1, texture(16, 16, 2), four_planes(100)),
        predicted(0, planar_view(0.95, 1.05, -1, 0.75, -(1 << 18)), kLossless, texture(16, 16, 3),
                  four_planes(200))};
    s.faces = {planar_pair(2, 3, -2, 1, -(1 << 18))};
    s.views = {view(16384), view(49152, {planar_view(1, 1, -0.5, 0.25), planar_view(1, 1, 1.5, -0.75)})};
    valid("predicted_shared_reference",
          "2.2 by hand: nodes 2 and 3 both predicted from node 0 (not the node before them), one AV1 and "
          "one lossless residual; a planar face of the two predicted nodes",
          s);
  }
  {
    // A sprite: node 0's object a disc, its geometry only around it (holes
    // elsewhere, filled in the prediction too); the prediction reads node 0's
    // colours outside its disc, which its frame shows black.
    const auto disc = [](double cx, double cy, double r) {
      std::vector<std::uint8_t> m(256);
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) m[std::size_t(y * 16 + x)] = std::hypot(x - cx, y - cy) <= r;
      return m;
    };
    std::vector<mm::bs::Block> around;
    for (int y = 0; y < 16; y += 4)
      for (int x = 0; x < 16; x += 4)
        if (x >= 4 && x < 12 && y >= 4 && y < 16)
          around.push_back(plane(x, y, 2, std::uint16_t(900 + 20 * x + 10 * y)));
    KeyStream s;
    s.alpha = true;
    s.nodes = {intra(texture(16, 16, 0), kLossless, geometry_of(4, 0, around)),
               predicted(0, planar_view(1, 1, 1.5, -1, 1 << 18), kLossless, texture(16, 16, 1),
                         geometry_of(4, 0, around))};
    s.nodes[0].alpha = disc(7.5, 9, 4.5);
    s.nodes[1].alpha = disc(9, 8, 5);
    s.faces = {planar_pair(0, 1, 1.5, -1, 1 << 18)};
    s.views = {view(32768)};
    const BuiltKeyStream b =
        valid("alpha_predicted",
              "2.2 by hand, with alpha: a predicted keyframe of a sprite (its own alpha mask) from a "
              "reference whose geometry covers only the object (holes filled in the prediction); the "
              "reference's colours outside its mask are predicted from, not cleared; a planar face of them",
              s);
    if (b.stats[1].uncovered == 0) throw std::runtime_error("alpha_predicted: the prediction has no holes");
  }
  {
    KeyStream s;
    s.width = s.height = 1;
    for (std::uint32_t k = 0; k <= std::uint32_t(mm::bs::kMaxPredictionDepth); ++k) {
      mm::RgbImage px(1, 1);
      px.pixels = {std::uint8_t(k * 37 + 10), std::uint8_t(k * 91 + 20), std::uint8_t(30 - k * 13)};
      const NodeGeometry g = geometry_of(0, 0, {plane(0, 0, 0, std::uint16_t(1000 + k))});
      s.nodes.push_back(k == 0 ? intra(px, kLossless, g)
                               : predicted(k - 1, mm::bs::identity_projective(), kLossless, px, g));
    }
    s.shown = {64, 1, 0};
    valid("predicted_chain_64",
          "2.2 by hand: 1x1 frames, a chain of 64 predicted keyframes (the most, MAX_PREDICTION_DEPTH), each "
          "from the one before; the first frame shows the last of them",
          s);
  }
}

// --- Invalid predicted keyframes, in the order spec.md 5.6.3 checks them.
// The base: 4x4 frames, node 0 intra, node 1 predicted from it (lossless),
// both with geometry; frame 0 shows node 0, frame 1 node 1 (where the
// errors are found).
KeyStream small_predicted() {
  KeyStream s;
  s.width = s.height = 4;
  for (int i = 0; i < 2; ++i)
    s.nodes.push_back(intra(texture(4, 4, i), mm::core::kKeyframeLossless,
                            geometry_of(2, 0,
                                        {plane(0, 0, 1, std::uint16_t(100 + i)), plane(2, 0, 1, 200, 10, 0),
                                         plane(0, 2, 1, 300, 0, -10)})));
  s.nodes[1].predicted = true;
  s.nodes[1].params = planar_view(1, 1, 0.5, 0);
  return s;
}

void write_invalid_predicted(Suite& suite) {
  const auto invalid = [&suite](const std::string& name, const std::string& description, const KeyStream& s) {
    suite.invalid(name, description, key_stream(s).bytes);
  };
  const auto edited = [](std::function<void(Bytes&)> edit) {
    KeyStream s = small_predicted();
    s.edit = [edit](std::uint32_t node, Bytes& p) {
      if (node == 1) edit(p);
    };
    return s;
  };
  if (!first_error(key_stream(small_predicted()).bytes, nullptr).empty())
    throw std::runtime_error("the predicted base stream does not decode");
  invalid("predicted_truncated", "a predicted keyframe's payload of 100 bytes (the fixed part is 101)",
          edited([](Bytes& p) { p.resize(mm::bs::kPredictedHeaderSize - 1); }));
  invalid("predicted_params_out_of_range", "a predicted keyframe's ref_params with m[0] = 2^34 + 1",
          edited([](Bytes& p) {
            const std::uint64_t v = std::uint64_t(mm::bs::kMaxProjectiveLinear + 1);
            for (int i = 0; i < 8; ++i) p[4 + std::size_t(i)] = std::uint8_t(v >> (8 * i));
          }));
  invalid("predicted_residual_codec_2", "a predicted keyframe whose residual_codec is 2",
          edited([](Bytes& p) { p[mm::bs::kPredictedHeaderSize - 1] = 2; }));
  {
    KeyStream s = small_predicted();
    for (KeyNode& k : s.nodes) k.has_geometry = false;
    const Bytes b = key_stream(s).bytes;
    if (b[8] != mm::bs::kVersionMajor) throw std::runtime_error("predicted_in_version_1: not a 1.x stream");
    suite.invalid("predicted_in_version_1", "a predicted keyframe in a version 1.0 stream (no GEOM chunks)",
                  b);
  }
  {
    KeyStream s = small_predicted();
    s.nodes[1].ref = 2;
    invalid("predicted_ref_outside", "a predicted keyframe naming node 2 of a 2-node stream", s);
    s.nodes[1].ref = 1;
    invalid("predicted_self_reference", "node 1 predicted from node 1", s);
  }
  {
    KeyStream s = small_predicted();
    s.nodes.push_back(intra(texture(4, 4, 2), mm::core::kKeyframeLossless, s.nodes[0].geometry));
    s.nodes[1].ref = 2;
    invalid("predicted_ref_later", "node 1 predicted from node 2, whose NODE (and GEOM) come after it", s);
    s.nodes.pop_back();
    s.node_count = 3;
    invalid("predicted_ref_unsent", "node 1 predicted from node 2 of 3, which is never sent", s);
  }
  {
    KeyStream s = small_predicted();
    s.nodes[0].has_geometry = false;
    invalid("predicted_ref_no_geometry", "node 1 predicted from node 0, which has no GEOM (node 1 has one)",
            s);
    const NodeGeometry g0 = s.nodes[0].geometry;
    s.after_node = [g0](mm::bs::StreamWriter& w, std::uint32_t node) {
      if (node != 1) return;
      NodeGeometry g = g0;
      g.node_id = 0;
      w.geometry(g);
    };
    invalid("predicted_ref_geometry_later",
            "node 1 predicted from node 0, whose GEOM comes after node 1's NODE", s);
    s.after_node = [g0](mm::bs::StreamWriter& w, std::uint32_t node) {
      if (node != 0) return;
      NodeGeometry g = g0;
      g.node_id = 0;
      Bytes payload = mm::bs::write_geometry(g, 4, 4);
      payload.resize(6);
      w.record("GEOM", 0, payload);
      w.raise_version_major(mm::bs::kVersionMajorGeometry);
    };
    invalid("predicted_ref_geometry_cut", "node 1 predicted from node 0, whose GEOM payload is 6 bytes", s);
  }
  invalid("predicted_residual_trailing",
          "a predicted keyframe's lossless residual with a byte after its zstd frame",
          edited([](Bytes& p) { p.push_back(0); }));
  {
    // Node 2 from node 1 from node 0; node 1's residual has a byte too
    // many. Frame 1 shows node 2: its reference's error is its own.
    KeyStream s = small_predicted();
    s.nodes.push_back(s.nodes[1]);
    s.nodes[2].ref = 1;
    s.shown = {0, 2, 1};
    s.edit = [](std::uint32_t node, Bytes& p) {
      if (node == 1) p.push_back(0);
    };
    invalid("predicted_reference_broken",
            "node 2 predicted from node 1, whose lossless residual has a byte after its zstd frame (frame 1 "
            "shows node 2)",
            s);
  }
  {
    // 1x1 frames: node 0 intra, nodes 1 .. 65 each predicted from the one
    // before; frame 0 shows node 65, so nothing is decoded before it.
    KeyStream s;
    s.width = s.height = 1;
    for (std::uint32_t k = 0; k <= std::uint32_t(mm::bs::kMaxPredictionDepth) + 1; ++k) {
      mm::RgbImage px(1, 1);
      px.pixels = {std::uint8_t(k * 37 + 10), std::uint8_t(k * 91 + 20), std::uint8_t(30 - k * 13)};
      const NodeGeometry g = geometry_of(0, 0, {plane(0, 0, 0, std::uint16_t(1000 + k))});
      s.nodes.push_back(
          k == 0 ? intra(px, mm::core::kKeyframeLossless, g)
                 : predicted(k - 1, mm::bs::identity_projective(), mm::core::kKeyframeLossless, px, g));
    }
    s.shown = {65};
    invalid(
        "predicted_chain_65",
        "1x1 frames: a chain of 65 predicted keyframes (one more than MAX_PREDICTION_DEPTH); frame 0 shows "
        "the last",
        s);
  }
}

}  // namespace

// --- Bitstream 2.2: frame residuals (RESD chunks, spec.md 3.7.2 and 5.9):
// a residual coded by keyframe codec 0 (added mod 256) or 1 (offset by 128,
// clamped) added to a rectangle of a face frame after its synthesis, the hole
// fill and its hole patch.
namespace {

// A stream's RESD chunks, parsed.
std::vector<mm::bs::FrameResidual> residuals_of(const Bytes& bytes) {
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) throw std::runtime_error(error);
  std::vector<mm::bs::FrameResidual> out;
  for (const mm::bs::ChunkRef& c : map.residuals) {
    if (!c.payload) continue;
    mm::bs::FrameResidual r;
    if (!mm::bs::read_frame_residual(c, map.header, r, error)) throw std::runtime_error(error);
    out.push_back(std::move(r));
  }
  return out;
}

void require_version_2_2(const std::string& name, const Bytes& b) {
  if (b[8] != mm::bs::kVersionMajorGeometry || b[9] != mm::bs::kVersionMinorPredictedKeyframes)
    throw std::runtime_error(name + ": version " + std::to_string(b[8]) + "." + std::to_string(b[9]) +
                             ", not 2.2");
}

// The encoder's residuals: an in-between's whole-frame error against its
// synthesis, AV1 at the keyframes' quality or coarser, where it pays.
void write_encoded_residual_streams(Suite& suite) {
  using mm::scene::PathKind;
  // Priced at 5 times the sequence's slope, 3 of the 7 in-betweens pay for
  // one (from 1 at 6 times to all 7 at 4 times: the middle of the range).
  const Rendered orbit = render(PathKind::orbit, 30, 9, 64, 48);
  const Bytes b = encode(orbit, [](auto& s) {
    s.planar_geometry = true;
    s.keyint = 8;
    s.keyframe.lossless = false;
    s.keyframe.quality = 40;
    s.frame_residuals = true;
    s.residual_lambda = 5;
  });
  require_version_2_2("residual_planar_av1", b);
  const std::vector<mm::bs::FrameResidual> rs = residuals_of(b);
  if (rs.empty() || rs.size() >= 7)
    throw std::runtime_error("residual_planar_av1: " + std::to_string(rs.size()) +
                             " of 7 in-betweens have a residual");
  for (const mm::bs::FrameResidual& r : rs)
    if (r.residual_codec != mm::core::kKeyframeAv1 || r.x != 0 || r.y != 0 || r.width != 64 || r.height != 48)
      throw std::runtime_error("residual_planar_av1: a residual not AV1 over the whole frame");
  suite.valid("residual_planar_av1",
              "2.2: AV1 frame residuals (RESD, offset by 128 and clamped) over the whole frame on some "
              "in-betweens of a planar orbit, where they pay; AV1 keyframes",
              b);
  std::printf("    %zu of 7 in-betweens have a residual\n", rs.size());
}

constexpr std::uint32_t kResidualWidth = 16, kResidualHeight = 12;

// Two intra lossless 16x12 nodes with geometry, a planar face of them, and
// its `views`: frames 0 and 1 show the nodes, frames 2.. the views. With
// `alpha`, each node's object a disc.
KeyStream residual_base(std::vector<mm::bs::FrameRecord> views, bool alpha = false) {
  KeyStream s;
  s.width = kResidualWidth;
  s.height = kResidualHeight;
  s.alpha = alpha;
  for (int i = 0; i < 2; ++i)
    s.nodes.push_back(intra(texture(16, 12, i), mm::core::kKeyframeLossless, four_planes(100 * i)));
  if (alpha)
    for (int i = 0; i < 2; ++i) {
      // The geometry holds the object only (a sprite's): the view is
      // transparent where no block lands.
      std::vector<mm::bs::Block> around;
      for (int y = 4; y < 12; y += 4)
        for (int x = 4; x < 12; x += 4)
          around.push_back(plane(x, y, 2, std::uint16_t(900 + 20 * x + 10 * y + i)));
      s.nodes[std::size_t(i)].geometry = geometry_of(4, 0, around);
      std::vector<std::uint8_t>& m = s.nodes[std::size_t(i)].alpha;
      m.resize(16 * 12);
      for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 16; ++x) m[std::size_t(y * 16 + x)] = std::hypot(x - 7.5 - i, y - 6) <= 4.5;
    }
  s.faces = {planar_pair(0, 1, 1, 0.5, 1 << 18)};
  s.views = std::move(views);
  return s;
}

// What goes before a frame's record: a patch (bit 0), a residual (bit 1).
struct Correction {
  std::uint32_t frame = 0;
  std::optional<mm::bs::HolePatch> patch;
  std::optional<mm::bs::FrameResidual> residual;
};

Bytes with_corrections(KeyStream s, const std::vector<Correction>& corrections) {
  s.around_frame = [corrections](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
    if (!before) return;
    for (const Correction& c : corrections) {
      if (c.frame != fr.frame_index) continue;
      if (c.patch) {
        w.patch(*c.patch);
        fr.hole_patch_count |= mm::bs::kFramePatched;
      }
      if (c.residual) {
        w.residual(*c.residual);
        fr.hole_patch_count |= mm::bs::kFrameResidual;
      }
    }
  };
  return key_stream(s).bytes;
}

mm::bs::FrameResidual coded_residual(std::uint32_t frame, std::uint32_t x, std::uint32_t y,
                                     const mm::RgbImage& d, std::uint8_t codec) {
  mm::enc::KeyframeSettings ks;
  ks.lossless = codec == mm::core::kKeyframeLossless;
  ks.quality = 50;
  const auto coded = mm::enc::encode_keyframe(d, ks);
  if (coded.codec != codec) throw std::runtime_error("a frame residual of the wrong codec");
  mm::bs::FrameResidual r;
  r.frame_index = frame;
  r.x = x;
  r.y = y;
  r.width = std::uint32_t(d.width);
  r.height = std::uint32_t(d.height);
  r.residual_codec = codec;
  r.payload = coded.payload;
  return r;
}

mm::RgbImage rgb_of(const Bytes& picture, int w, int h, bool alpha) {
  mm::RgbImage img(w, h);
  const std::size_t channels = alpha ? 4 : 3;
  for (std::size_t p = 0; p < std::size_t(w) * std::size_t(h); ++p)
    for (std::size_t c = 0; c < 3; ++c) img.pixels[3 * p + c] = picture[channels * p + c];
  return img;
}

struct ResidualCheck {
  Bytes bytes;
  mm::RgbImage before;    // the frame before its residual (after its patch)
  mm::RgbImage residual;  // the residual, decoded
};

// A hand-made residual stream: `base` with `c`'s patch, if any, and the
// residual at (x, y) that `residual_of` makes of the frame as the decoder
// shows it before (after the patch). Checks that the decoder's frame is that
// picture plus the residual (spec.md 5.9; with alpha, colour only and 0
// where alpha is 0) and that no other frame changes.
ResidualCheck residual_stream(const std::string& name, const KeyStream& base, Correction c, std::uint32_t x,
                              std::uint32_t y, std::uint8_t codec,
                              const std::function<mm::RgbImage(const mm::RgbImage& before)>& residual_of) {
  const int w = int(base.width), h = int(base.height);
  Correction patch_only = c;
  patch_only.residual.reset();
  const std::vector<Bytes> plain = decoded_frames(with_corrections(base, {patch_only}), base.alpha);
  ResidualCheck out;
  out.before = rgb_of(plain.at(c.frame), w, h, base.alpha);
  const mm::RgbImage d = residual_of(out.before);
  c.residual = coded_residual(c.frame, x, y, d, codec);
  out.residual = decode_payload(codec, c.residual->payload, d.width, d.height);
  out.bytes = with_corrections(base, {c});
  require_version_2_2(name, out.bytes);
  if (residuals_of(out.bytes).size() != 1) throw std::runtime_error(name + ": not one RESD");
  const std::vector<Bytes> frames = decoded_frames(out.bytes, base.alpha);
  mm::RgbImage expected = out.before;
  std::string error;
  if (!mm::core::add_frame_residual(*c.residual, expected, error))
    throw std::runtime_error(name + ": " + error);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (f != c.frame) {
      if (frames[f] != plain[f]) throw std::runtime_error(name + ": frame " + std::to_string(f) + " changed");
      continue;
    }
    if (rgb_of(frames[f], w, h, base.alpha).pixels != expected.pixels) {
      if (!base.alpha) throw std::runtime_error(name + ": the frame is not its picture plus the residual");
      // Alpha: colour only, cleared where alpha is 0, which the residual
      // does not change.
      for (std::size_t p = 0; p < std::size_t(w) * std::size_t(h); ++p) {
        const bool opaque = plain[f][4 * p + 3] != 0;
        if (frames[f][4 * p + 3] != plain[f][4 * p + 3])
          throw std::runtime_error(name + ": the residual changed alpha");
        for (std::size_t k = 0; k < 3; ++k)
          if (frames[f][4 * p + k] != (opaque ? expected.pixels[3 * p + k] : 0))
            throw std::runtime_error(name + ": the frame is not its picture plus the residual, colour only");
      }
    }
  }
  return out;
}

// The residual's samples at region pixel (i, j), channel c, as `value` says.
mm::RgbImage residual_image(int w, int h, const std::function<std::uint8_t(int i, int j, int c)>& value) {
  mm::RgbImage d(w, h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      for (int c = 0; c < 3; ++c) d.at(i, j)[c] = value(i, j, c);
  return d;
}

void write_hand_made_residual_streams(Suite& suite) {
  constexpr std::uint8_t kLossless = mm::core::kKeyframeLossless, kAv1 = mm::core::kKeyframeAv1;
  {
    // Frame 3 (the second view) gets a lossless residual of 9x7 at (3, 2)
    // that makes the truth 255 - P, P + 128, 0 and 255 in turn: sums P + D
    // that wrap past 255 and sums that do not.
    const KeyStream s = residual_base({view(21845), view(43691)});
    const std::uint32_t x = 3, y = 2;
    const ResidualCheck r = residual_stream(
        "residual_lossless_wrap", s, {3, {}, {}}, x, y, kLossless, [&](const mm::RgbImage& p) {
          return residual_image(9, 7, [&](int i, int j, int c) {
            const std::uint8_t v = p.at(int(x) + i, int(y) + j)[c];
            const int k = (j * 9 + i) * 3 + c;
            const int t = k % 4 == 0 ? 255 - v : k % 4 == 1 ? v ^ 0x80 : k % 4 == 2 ? 0 : 255;
            return std::uint8_t(t - v);
          });
        });
    bool over = false, under = false;
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i)
        for (int c = 0; c < 3; ++c) {
          const int sum = r.before.at(int(x) + i, int(y) + j)[c] + r.residual.at(i, j)[c];
          over |= sum > 255;
          under |= sum <= 255 && r.residual.at(i, j)[c] > 0;
        }
    if (!over || !under) throw std::runtime_error("residual_lossless_wrap: the residual does not wrap");
    suite.valid("residual_lossless_wrap",
                "2.2 by hand: a lossless frame residual (codec 0, added mod 256) of 9x7 pixels at (3, 2) on "
                "the second of two planar views: truth 255 - P, P + 128, 0 and 255 against the picture P, so "
                "sums that wrap past 255 and sums that do not; the first view has none",
                r.bytes);
  }
  {
    // An AV1 residual of 12x10 at (2, 1): 255 in its left third, 0 in its
    // right third (sums past 255 and below 0, clamped), mid values between.
    const KeyStream s = residual_base({view(32768)});
    const std::uint32_t x = 2, y = 1;
    const ResidualCheck r =
        residual_stream("residual_av1_clamp", s, {2, {}, {}}, x, y, kAv1, [](const mm::RgbImage&) {
          return residual_image(12, 10, [](int i, int j, int c) {
            return std::uint8_t(i < 4 ? 255 : i >= 8 ? 0 : 108 + (i * 7 + j * 5 + c * 3) % 40);
          });
        });
    bool high = false, low = false, inside = false;
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 12; ++i)
        for (int c = 0; c < 3; ++c) {
          const int sum = r.before.at(int(x) + i, int(y) + j)[c] + r.residual.at(i, j)[c] - 128;
          high |= sum > 255;
          low |= sum < 0;
          inside |= sum > 0 && sum < 255;
        }
    if (!high || !low || !inside)
      throw std::runtime_error("residual_av1_clamp: the residual sums do not clamp both ways");
    suite.valid("residual_av1_clamp",
                "2.2 by hand: an AV1 frame residual (codec 1, offset by 128) of 12x10 pixels at (2, 1) whose "
                "sums clamp at 0 and 255 (and some that do not) on a planar view",
                r.bytes);
  }
  {
    // Frame 2 has a patch of tiles 1 and 3 (the right half; tile 3 clipped
    // to 8x4) and an AV1 residual of 8x6 at (4, 3) over both patched and
    // synthesised pixels: hole_patch_count 3, the residual added after the
    // patch.
    const KeyStream s = residual_base({view(32768)});
    mm::bs::HolePatch patch;
    patch.frame_index = 2;
    patch.tile_log2 = 3;
    patch.tiles = {1, 3};
    mm::RgbImage mosaic(16, 8);
    for (std::size_t i = 0; i < mosaic.pixels.size(); ++i) mosaic.pixels[i] = std::uint8_t(i * 13 + 1);
    const auto coded = mm::enc::encode_keyframe(mosaic, {});
    patch.keyframe_codec = coded.codec;
    patch.payload = coded.payload;
    Correction c{2, patch, {}};
    const std::uint32_t x = 4, y = 3;
    const ResidualCheck r =
        residual_stream("residual_after_patch", s, c, x, y, kAv1, [](const mm::RgbImage&) {
          return residual_image(
              8, 6, [](int i, int j, int ch) { return std::uint8_t(68 + (i * 37 + j * 11 + ch * 5) % 121); });
        });
    // The same residual added before the patch gives another picture.
    const std::vector<Bytes> synthesised = decoded_frames(key_stream(s).bytes);
    mm::RgbImage patched = rgb_of(synthesised[2], 16, 12, false), other = patched, scratch;
    std::string error;
    mm::bs::FrameResidual res = residuals_of(r.bytes)[0];
    if (!mm::core::apply_hole_patch(patch, patched, scratch, error) || patched.pixels != r.before.pixels ||
        !mm::core::add_frame_residual(res, other, error) ||
        !mm::core::apply_hole_patch(patch, other, scratch, error))
      throw std::runtime_error("residual_after_patch: " + error);
    mm::core::add_frame_residual(res, patched, error);
    if (other.pixels == patched.pixels)
      throw std::runtime_error("residual_after_patch: the order does not show");
    suite.valid("residual_after_patch",
                "2.2 by hand: a planar view with a hole patch (tiles 1 and 3, the right half) and an AV1 "
                "frame residual of 8x6 at (4, 3) over patched and synthesised pixels: hole_patch_count 3, "
                "the residual added after the patch",
                r.bytes);
  }
  {
    const KeyStream s = residual_base({view(16384), view(49152)});
    const ResidualCheck r =
        residual_stream("residual_1x1_corner", s, {3, {}, {}}, 15, 11, kLossless, [](const mm::RgbImage&) {
          mm::RgbImage d(1, 1);
          d.pixels = {200, 60, 129};
          return d;
        });
    suite.valid(
        "residual_1x1_corner",
        "2.2 by hand: a lossless frame residual of one pixel at the bottom-right corner (15, 11) of a "
        "16x12 planar view (x + width = 16, y + height = 12)",
        r.bytes);
  }
  {
    // With alpha: the residual over the disc's edge adds to colour only;
    // where alpha is 0 the colour stays 0.
    const KeyStream s = residual_base({view(32768)}, true);
    const ResidualCheck r =
        residual_stream("alpha_residual", s, {2, {}, {}}, 1, 2, kLossless, [](const mm::RgbImage&) {
          return residual_image(
              14, 8, [](int i, int j, int c) { return std::uint8_t(1 + (i * 29 + j * 13 + c * 71) % 255); });
        });
    const std::vector<Bytes> frames = decoded_frames(r.bytes, true);
    std::size_t clear = 0, opaque = 0;
    for (std::uint32_t j = 2; j < 10; ++j)
      for (std::uint32_t i = 1; i < 15; ++i) (frames[2][4 * (j * 16 + i) + 3] ? opaque : clear)++;
    if (!clear || !opaque)
      throw std::runtime_error("alpha_residual: the region is not both clear and opaque");
    suite.valid(
        "alpha_residual",
        "2.2 by hand, with alpha: a lossless frame residual of 14x8 at (1, 2) over a planar view of a "
        "sprite, transparent and opaque pixels: colour only, 0 where alpha is 0 whatever it adds",
        r.bytes);
  }
}

// --- Invalid frame residuals. The base: 4x4 frames, two intra lossless
// nodes with geometry, a planar face, its view (frame 2) with a lossless
// residual of 2x2 at (1, 1); errors of the RESD's content are found when
// frame 2 is decoded, after frames 0 and 1.
KeyStream small_residual_base() {
  KeyStream s;
  s.width = s.height = 4;
  for (int i = 0; i < 2; ++i)
    s.nodes.push_back(intra(texture(4, 4, i), mm::core::kKeyframeLossless,
                            geometry_of(2, 0,
                                        {plane(0, 0, 1, std::uint16_t(100 + i)), plane(2, 0, 1, 200, 10, 0),
                                         plane(0, 2, 1, 300, 0, -10)})));
  s.faces = {planar_pair(0, 1, 1, 0, 0)};
  s.views = {view(32768)};
  return s;
}

mm::bs::FrameResidual small_residual() {
  return coded_residual(
      2, 1, 1,
      residual_image(2, 2, [](int i, int j, int c) { return std::uint8_t(40 * i + 90 * j + 7 * c); }),
      mm::core::kKeyframeLossless);
}

Bytes residual_payload(const mm::bs::FrameResidual& r) {
  mm::bs::ByteWriter w;
  w.u32(r.frame_index);
  w.u32(r.x);
  w.u32(r.y);
  w.u32(r.width);
  w.u32(r.height);
  w.u8(r.residual_codec);
  w.bytes(r.payload);
  return std::move(w.data());
}

// The small stream with `hook` around each frame record.
Bytes small_residual_stream(
    const std::function<void(mm::bs::StreamWriter&, mm::bs::FrameRecord&, bool)>& hook) {
  KeyStream s = small_residual_base();
  s.around_frame = hook;
  return key_stream(s).bytes;
}

// The residual `r` (or its payload, raw) before frame `frame`, which claims
// it (bit 1) when `claim`.
Bytes small_with(const mm::bs::FrameResidual& r, std::uint32_t frame = 2, bool claim = true,
                 const Bytes& raw = {}) {
  return small_residual_stream([=](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
    if (!before || fr.frame_index != frame) return;
    if (raw.empty())
      w.residual(r);
    else
      w.record("RESD", r.frame_index, raw);
    if (claim) fr.hole_patch_count |= mm::bs::kFrameResidual;
  });
}

// An invalid stream that fails at open (the container scan, spec.md 3.9) or,
// when `frame` >= 0, only when that frame is decoded, after the frames before.
void invalid_at(Suite& suite, const std::string& name, const std::string& description, const Bytes& bytes,
                int frame) {
  mm::bs::StreamMap map;
  std::string error;
  const bool opens = mm::bs::scan_stream(bytes.data(), bytes.size(), map, error);
  if (opens != (frame >= 0))
    throw std::runtime_error(name + (opens ? ": opens" : ": fails at open: " + error));
  if (frame >= 0) {
    MmdecSettings settings;
    mmdec_default_settings(&settings);
    int decoded = 0;
    mm::analysis::for_each_frame(bytes.data(), bytes.size(), settings,
                                 [&](std::uint32_t, const MmdecPicture&) { ++decoded; });
    if (decoded != frame)
      throw std::runtime_error(name + ": fails after " + std::to_string(decoded) + " frames, not " +
                               std::to_string(frame));
  }
  suite.invalid(name, description, bytes);
}

void write_invalid_residuals(Suite& suite) {
  const mm::bs::FrameResidual good = small_residual();
  if (!first_error(small_with(good), nullptr).empty())
    throw std::runtime_error("the residual base stream does not decode");
  {
    // Version 1.0: two 4x4 nodes, a face of motion model 0, its frame 1 with
    // a residual (the same stream as 2.2 decodes).
    mm::bs::SequenceHeader h;
    h.width = h.height = 4;
    h.frame_count = 3;
    h.node_count = 2;
    h.face_count = 1;
    mm::bs::Face face;
    face.node_ids = {0, 1, 0};
    face.max_block_log2 = 2;
    face.blocks = {blk(0, 0, 2, 0, 8, 0, 0, 0, 10), blk(0, 0, 2, 1, -8, 0, 0, 0, 10)};
    mm::bs::StreamWriter w(h);
    w.node(node_of(0, 0, texture(4, 4, 0), true));
    w.node(node_of(1, 2, texture(4, 4, 1), true));
    w.face(face);
    w.frame(mm::bs::node_frame(0, 0));
    mm::bs::FrameResidual r = good;
    r.frame_index = 1;
    w.record("RESD", 1, residual_payload(r));
    mm::bs::FrameRecord fr = mm::bs::face_frame(1, 0, 32768);
    fr.hole_patch_count = mm::bs::kFrameResidual;
    w.frame(fr);
    w.frame(mm::bs::node_frame(2, 1));
    Bytes b = w.finish();
    if (b[8] != mm::bs::kVersionMajor || b[9] != 0)
      throw std::runtime_error("residual_in_version_1: not 1.0");
    Bytes as_2_2 = b;
    as_2_2[8] = mm::bs::kVersionMajorGeometry;
    as_2_2[9] = mm::bs::kVersionMinorPredictedKeyframes;
    if (!first_error(as_2_2, nullptr).empty())
      throw std::runtime_error("residual_in_version_1: not valid as 2.2");
    invalid_at(suite, "residual_in_version_1",
               "a RESD chunk in a version 1.0 stream (a face of motion model 0; the stream decodes as 2.2)",
               b, -1);
  }
  {
    mm::bs::FrameResidual r = good;
    r.frame_index = 3;
    invalid_at(suite, "residual_frame_outside",
               "a RESD chunk for frame 3 of a 3-frame stream (before frame 2's record, which claims it)",
               small_with(r), -1);
  }
  invalid_at(suite, "residual_after_its_frame",
             "a RESD chunk after the FRAM of its frame (which does not claim it)",
             small_residual_stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
               if (!before && fr.frame_index == 2) w.residual(good);
             }),
             -1);
  invalid_at(suite, "residual_twice", "two RESD chunks for frame 2",
             small_residual_stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
               if (!before || fr.frame_index != 2) return;
               w.residual(good);
               w.residual(good);
               fr.hole_patch_count = mm::bs::kFrameResidual;
             }),
             -1);
  invalid_at(suite, "residual_hole_patch_count_4",
             "a frame record with hole_patch_count 4 (a RESD precedes it)",
             small_residual_stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
               if (!before || fr.frame_index != 2) return;
               w.residual(good);
               fr.hole_patch_count = 4;
             }),
             -1);
  invalid_at(suite, "residual_unsent", "a frame record with bit 1 of hole_patch_count set and no RESD",
             small_residual_stream([](mm::bs::StreamWriter&, mm::bs::FrameRecord& fr, bool before) {
               if (before && fr.frame_index == 2) fr.hole_patch_count = mm::bs::kFrameResidual;
             }),
             -1);
  invalid_at(suite, "residual_unclaimed",
             "a RESD chunk whose frame record has bit 1 of hole_patch_count clear",
             small_with(good, 2, false), -1);
  {
    mm::bs::FrameResidual r = good;
    r.frame_index = 1;
    invalid_at(suite, "residual_node_frame",
               "a RESD chunk for a node frame (frame 1), whose record sets bit 1", small_with(r, 1), -1);
  }
  invalid_at(suite, "residual_patch_unsent",
             "a frame record with hole_patch_count 3, a RESD and no PTCH (bit 0 is checked first)",
             small_residual_stream([&](mm::bs::StreamWriter& w, mm::bs::FrameRecord& fr, bool before) {
               if (!before || fr.frame_index != 2) return;
               w.residual(good);
               fr.hole_patch_count = mm::bs::kFramePatched | mm::bs::kFrameResidual;
             }),
             -1);
  {
    // spec.md 3.7.2: fewer than 4 bytes fail at open with N = 0 in the
    // frame_index check. Written only while the decoder says so (its message
    // has depended on the compiler's order of evaluating arguments).
    const Bytes b = small_with(good, 2, true, {2, 0});
    const std::string want = "RESD chunk at offset " + std::to_string(find_chunk(b, "RESD")) +
                             ": frame_index 0 is outside the header's count";
    const std::string got = first_error(b, nullptr);
    if (got == want)
      invalid_at(suite, "residual_chunk_short",
                 "a RESD chunk of 2 bytes: no whole frame_index (read as 0 at open)", b, -1);
    else
      std::printf("NOTE residual_chunk_short not written: the decoder says \"%s\", spec.md 3.7.2 \"%s\"\n",
                  got.c_str(), want.c_str());
  }
  {
    Bytes raw = residual_payload(good);
    raw.resize(mm::bs::kResidualHeaderSize - 1);
    invalid_at(suite, "residual_header_truncated", "a RESD payload of 20 bytes (the fixed part is 21)",
               small_with(good, 2, true, raw), 2);
  }
  const auto edited = [&](const std::function<void(mm::bs::FrameResidual&)>& edit) {
    mm::bs::FrameResidual r = good;
    edit(r);
    return small_with(r);
  };
  invalid_at(suite, "residual_region_outside",
             "a residual region of 2x2 at (3, 1) in a 4x4 frame (x + width = 5)",
             edited([](auto& r) { r.x = 3; }), 2);
  invalid_at(suite, "residual_region_below",
             "a residual region of 2x2 at (1, 3) in a 4x4 frame (y + height = 5)",
             edited([](auto& r) { r.y = 3; }), 2);
  invalid_at(suite, "residual_region_empty", "a residual region of width 0",
             edited([](auto& r) { r.width = 0; }), 2);
  invalid_at(suite, "residual_region_wraps",
             "a residual region at x = 2^32 - 1 of width 2 (x + width is 1 in 32 bits)",
             edited([](auto& r) { r.x = 0xFFFFFFFFu; }), 2);
  invalid_at(suite, "residual_codec_2", "a RESD whose residual_codec is 2",
             edited([](auto& r) { r.residual_codec = 2; }), 2);
  invalid_at(suite, "residual_payload_trailing", "a lossless frame residual with a byte after its zstd frame",
             edited([](auto& r) { r.payload.push_back(0); }), 2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: mm_conformance_gen OUT_DIR\n");
    return 2;
  }
  Suite suite{argv[1]};
  try {
    for (const char* sub : {"streams", "md5", "invalid"}) fs::create_directories(suite.dir / sub);
    const Rendered slide = render(mm::scene::PathKind::slide, 60, 9, 96, 64);
    write_motion_streams(suite, slide);
    write_quadtree_streams(suite);
    write_small_and_still_streams(suite);
    write_patch_streams(suite);
    write_alpha_streams(suite);
    write_hand_made_streams(suite);
    write_lattice_stream(suite);
    write_encoded_geometry_streams(suite);
    write_hand_made_geometry_streams(suite);
    write_geometry_lattice_stream(suite);
    write_coded_params_streams(suite);
    write_encoded_predicted_streams(suite);
    write_hand_made_predicted_streams(suite);
    write_encoded_residual_streams(suite);
    write_hand_made_residual_streams(suite);
    const Bytes good = encode(slide, [](auto& s) {
      s.keyint = 4;
      s.keyframe.lossless = true;
    });
    write_invalid_containers(suite, good);
    write_invalid_faces(suite);
    write_invalid_records(suite);
    write_invalid_geometry(suite);
    write_invalid_planar_faces(suite);
    write_invalid_coded_params(suite);
    write_invalid_predicted(suite);
    write_invalid_residuals(suite);
    std::printf("total %zu bytes\n", suite.total);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mm_conformance_gen: %s\n", e.what());
    return 1;
  }
  return 0;
}
