// The decoded form of the stream's syntax structures (spec.md section 3). The
// names match spec.md so the two can be read side by side.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mm/bitstream/fixed_point.h"

namespace mm::bs {

// --- Limits (spec.md section 6). A decoder must accept every stream inside
// them and reject every stream outside them with an error.
inline constexpr std::uint32_t kMaxDimension = 16384;
inline constexpr std::uint32_t kMaxFrames = 1u << 24;
inline constexpr std::uint32_t kMaxNodes = 1u << 20;
inline constexpr std::uint32_t kMaxFaces = 1u << 20;
inline constexpr int kMaxBlockLog2 = 8;
inline constexpr std::uint32_t kMaxChunkSize = 1u << 30;

// Version 2.0 adds node geometry (GEOM chunks) and motion_model 2. A stream
// without them is a 1.x stream and says so; decoders read both majors.
inline constexpr std::uint8_t kVersionMajor = 1;
inline constexpr std::uint8_t kVersionMinor = 0;
inline constexpr std::uint8_t kVersionMajorGeometry = 2;
// The lowest version_minor of a version 2 stream with coded frame params.
inline constexpr std::uint8_t kVersionMinorCodedParams = 1;
inline constexpr std::uint8_t kMotionModelTrajectory = 0, kMotionModelProjective = 1, kMotionModelPlanar = 2;
// Models whose sources move by projective params (per frame or endpoints).
inline constexpr bool uses_projective_params(std::uint8_t motion_model) {
  return motion_model == kMotionModelProjective || motion_model == kMotionModelPlanar;
}
// The lowest version_minor of a stream with hole patches (PTCH chunks).
inline constexpr std::uint8_t kVersionMinorPatches = 1;
// The lowest version_minor of a stream with alpha (sequence header flag
// kSeqFlagAlpha: a sprite, spec.md 3.4).
inline constexpr std::uint8_t kVersionMinorAlpha = 2;
// sequence_header() flags; every other bit is reserved (zero).
inline constexpr std::uint32_t kSeqFlagAlpha = 1;
inline constexpr int kMinPatchTileLog2 = 3, kMaxPatchTileLog2 = 6;

// --- sequence_header()
struct SequenceHeader {
  std::uint32_t width = 0, height = 0;
  std::uint8_t pixel_format = 0;  // 0: 8-bit R'G'B' 4:4:4
  // ISO/IEC 23091-2 code points; defaults describe sRGB.
  std::uint8_t colour_primaries = 1, transfer_characteristics = 13, matrix_coefficients = 0;
  std::uint8_t full_range = 1;
  std::uint32_t frame_rate_num = 30, frame_rate_den = 1;
  std::uint32_t frame_count = 0, node_count = 0, face_count = 0;
  // kSeqFlagAlpha: a sprite (an object alone): every node carries an alpha
  // mask, pictures have alpha, nothing is hole-filled (spec.md 5.8).
  bool alpha = false;
};

// Informative: the camera a node was rendered from (not used to decode).
struct NodeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 12> cam_to_world{};  // 3x4, row-major, OpenGL axes
};

// --- node(): a keyframe image plus its camera.
struct Node {
  std::uint32_t node_id = 0;
  std::uint32_t frame_index = 0;  // the frame it shows
  NodeCamera camera;
  std::int32_t lattice_col = -1, lattice_row = -1;
  std::uint8_t keyframe_codec = 0;  // 0: lossless MED+zstd, 1: AV1 intra
  std::vector<std::uint8_t> payload;
  // Streams with alpha only: the keyframe's alpha mask, coded (alpha_mask.h).
  std::vector<std::uint8_t> alpha;
};

// One quadtree block of a source keyframe: the pixels [x, x + size) x
// [y, y + size) (clipped to the image) moving as one along its trajectory.
struct Block {
  std::uint16_t x = 0;
  std::uint16_t y = 0;
  std::uint8_t size_log2 = 0;  // block side 1 << size_log2
  std::uint8_t source = 0;     // index into the face's sources
  bool has_quadratic = false;
  std::int32_t linear_x = 0, linear_y = 0;        // c1, 1/16 px
  std::int32_t quadratic_x = 0, quadratic_y = 0;  // c2, 1/16 px; zero unless has_quadratic
  // Relative disparity (0 = infinitely far), used for the drawing order, to
  // blend samples of one surface and to prefer the background when filling.
  std::uint16_t disparity = 0;
  // motion_model 1: the anchor's disparity in its source camera, in the
  // face's parallax unit; moves the block with the frame's projective params.
  // motion_model 2 (node geometry): the disparity plane's value at the
  // anchor, equal to `disparity`.
  std::uint16_t parallax = 0;
  // motion_model 2: the plane's gradients, disparity per pixel in
  // 2^-kGradientFracBits (node_geometry.h).
  std::int32_t gradient_x = 0, gradient_y = 0;
};

// --- face(): the blocks of 2 (an arc) or 3 source nodes, in drawing order.
struct Face {
  std::uint32_t face_id = 0;
  std::uint8_t source_count = 2;
  std::array<std::uint32_t, 3> node_ids{};
  // 0: polynomial trajectories, 1: projective, 2: planar blocks of the nodes'
  // geometry (GEOM chunks), drawn backward through their plane's motion.
  std::uint8_t motion_model = 0;
  std::uint8_t resampling = 1;  // 0: nearest pixel, 1: bilinear at 1/16 px
  std::uint8_t max_block_log2 = 5;
  // motion_model 1: endpoints[s][j] takes source s's pixels to node j's
  // camera (j < source_count); views between coded frames blend them.
  std::array<std::array<ProjectiveParams, 3>, 3> endpoints{};
  std::vector<Block> blocks;
};

enum class FrameType : std::uint8_t { node = 0, face = 1 };

// --- frame(): how one displayed frame is made.
struct FrameRecord {
  std::uint32_t frame_index = 0;
  FrameType type = FrameType::node;
  std::uint32_t ref_id = 0;  // node_id or face_id
  std::uint32_t t = 0;       // face frames: 1/65536, in [0, 65536]: weight of source 1
  std::uint32_t t2 = 0;      // three-source faces: weight of source 2; t + t2 <= 65536
  // Faces with motion_model 1: each source's exact params for this frame.
  std::vector<ProjectiveParams> projective;
  // Version 2: the params are coded as residuals against their prediction
  // (spec.md 4.10), in steps of 2^param_shifts[class]. The writer codes them
  // so when they are representable, raw otherwise.
  bool params_coded = false;
  std::array<std::uint8_t, 3> param_shifts{};
  // Bit 0 (kFramePatched): a PTCH chunk (sent pixels) for this frame
  // precedes the record; bit 1 (kFrameResidual, version 2.2): a RESD chunk.
  std::uint32_t hole_patch_count = 0;
};
inline constexpr std::uint32_t kFramePatched = 1, kFrameResidual = 2;

// --- frame_residual() (version 2.2): a correction added to a rectangle of a
// face frame after synthesis and its hole patch, coded by a keyframe codec
// like a predicted keyframe's residual (0: added mod 256, 1: offset by 128).
struct FrameResidual {
  std::uint32_t frame_index = 0;
  std::uint32_t x = 0, y = 0, width = 0, height = 0;
  std::uint8_t residual_codec = 1;
  std::vector<std::uint8_t> payload;
};
inline constexpr std::size_t kResidualHeaderSize = 21;

// --- hole_patch(): tiles of a face frame whose pixels are sent, replacing
// what synthesis and hole fill made there. The tiles are packed into a
// mosaic image coded with a keyframe codec.
struct HolePatch {
  std::uint32_t frame_index = 0;
  std::uint8_t tile_log2 = 4;
  std::vector<std::uint32_t> tiles;  // raster indices into the frame's tile grid, increasing
  std::uint8_t keyframe_codec = 0;
  std::vector<std::uint8_t> payload;  // the mosaic, coded
};

// Tiles across and down a width x height frame.
inline std::uint32_t patch_tiles_across(std::uint32_t width, int tile_log2) {
  return (width + (1u << tile_log2) - 1) >> tile_log2;
}

// The mosaic holds tile i at column i % columns, row i / columns, where
// columns is the smallest c with c * c >= tile_count.
inline std::uint32_t patch_mosaic_columns(std::uint32_t tile_count) {
  std::uint32_t c = 1;
  while (std::uint64_t(c) * c < tile_count) ++c;
  return c;
}

inline FrameRecord node_frame(std::uint32_t frame_index, std::uint32_t node_id) {
  FrameRecord f;
  f.frame_index = frame_index;
  f.type = FrameType::node;
  f.ref_id = node_id;
  return f;
}

inline FrameRecord face_frame(std::uint32_t frame_index, std::uint32_t face_id, std::uint32_t t,
                              std::vector<ProjectiveParams> projective = {}, std::uint32_t t2 = 0) {
  FrameRecord f;
  f.frame_index = frame_index;
  f.type = FrameType::face;
  f.ref_id = face_id;
  f.t = t;
  f.t2 = t2;
  f.projective = std::move(projective);
  return f;
}

struct IndexEntry {
  std::array<char, 4> type{};
  std::uint32_t id = 0;
  std::uint64_t offset = 0;
};

}  // namespace mm::bs
