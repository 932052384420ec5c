// Writes the conformance suite: valid streams with their per-frame MD5s and
// a one-line description each, and invalid streams with the exact error a
// decoder must report. The MD5s come from this project's decoder, which the
// suite then holds to them on every build.
//   mm_conformance_gen OUT_DIR   (OUT_DIR/streams, OUT_DIR/md5, OUT_DIR/invalid)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <tuple>
#include <vector>

#include "mm/analysis/stream_md5.h"
#include "mm/bitstream/alpha_mask.h"
#include "mm/bitstream/crc32.h"
#include "mm/bitstream/stream.h"
#include "mm/encoder/face_encoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/sequence_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmdec/mmdec.h"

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
    const Bytes good = encode(slide, [](auto& s) {
      s.keyint = 4;
      s.keyframe.lossless = true;
    });
    write_invalid_containers(suite, good);
    write_invalid_faces(suite);
    write_invalid_records(suite);
    std::printf("total %zu bytes\n", suite.total);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mm_conformance_gen: %s\n", e.what());
    return 1;
  }
  return 0;
}
