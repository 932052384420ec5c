// Encodes a whole sequence into one stream: keyframes every `keyint` frames
// (and at the last frame), an arc between each pair of neighbouring
// keyframes, and a frame record per frame.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "mm/encoder/arc_encoder.h"
#include "mm/encoder/keyframe_encoder.h"
#include "mm/encoder/source.h"

namespace mm::enc {

// What morphing cannot make in a frame that was not rendered: a byte per
// pixel (row-major), 0 where the synthesis stands, else a set of reasons.
struct MissingPixels {
  // kUnseen: the frame's own depth (FrameSource::depth_only) puts a surface
  // there that neither keyframe sees.
  static constexpr std::uint8_t kHole = 1, kDisagree = 2, kUnseen = 4;
  std::vector<std::uint8_t> reasons;
  std::size_t holes = 0, disagree = 0, unseen = 0, total = 0;  // pixels with each reason; total: any
};

struct SequenceSettings {
  int keyint = 8;
  // --keyint auto: keyframes only where the in-betweens would otherwise
  // fall short, at most max_keyint frames apart. An arc is long enough while
  // its worst in-between reaches psnr_target (dB); where the scene keeps
  // interpolation below that (fine point-sampled texture caps every method
  // well below the keyframes), while any in-between misses at most
  // hole_limit more of the frame than the shortest arc from the same
  // keyframe does (holes that arc has are untrackable pixels, counted up to
  // 5%) and it stays within psnr_drop dB of that arc; or while its worst
  // in-between's error beyond that arc's (what interpolation adds to the
  // noise floor a path tracer's renders leave) stays within half the
  // error of psnr_target.
  bool adaptive_keyframes = false;
  // With adaptive_keyframes: place them by rate and distortion instead (the
  // arc length with the lowest cost per frame at the keyframe codec's
  // exchange rate between bits and error; psnr_target is then not used).
  bool rd_keyframes = false;
  double psnr_target = 35.0;
  double psnr_drop = 4.0;
  double hole_limit = 0.01;
  int max_keyint = 64;
  ArcSettings arc = [] {
    ArcSettings a;
    a.motion_model = -1;  // per arc, whichever model is closer
    return a;
  }();
  KeyframeSettings keyframe;
  // A size target for the whole stream, bytes (0: none). Keyframes are placed
  // as above; the search then picks the highest keyframe quality whose
  // stream fits. Needs lossy keyframes.
  std::size_t target_bytes = 0;
  // Sent pixels (hole patches): tiles of an in-between that hold holes (no
  // block arrived: the fill guessed), coded with the keyframe codec where the
  // fill misses by more than they cost, priced by the keyframe codec's own
  // rate-distortion slope times patch_lambda (higher: fewer patches). With
  // patch_any_tile, any tile may be sent (a coded correction for regions that
  // interpolation gets wrong, e.g. aliased texture). Off with a size target.
  bool hole_patches = false;  // measured: on by default they cost more rate than they give
  // The quadtree by rate and distortion (ArcSettings::rd_lambda) at the
  // keyframe codec's rate-distortion slope times map_lambda, instead of by
  // arc.threshold_px.
  bool rd_quadtree = false;
  double map_lambda = 1.0;
  bool patch_any_tile = false;
  int patch_tile_log2 = 4;
  double patch_lambda = 1.0;
  bool bilinear = true;  // the faces' resampling
  // Bitstream 2.0: one geometry per keyframe (GEOM), fitted planes drawn with
  // their exact motion (motion_model 2); the arcs planned with `arc` are then
  // rewritten over it. arc.threshold_px bounds its blocks' placement error.
  bool planar_geometry = true;
  int geometry_max_block_log2 = 7;
  // A sprite (paper 4.4): the frames show one object; pixels whose depth is
  // kTransparentDepth are not part of it. The stream has alpha: blocks carry
  // only the object's pixels, each keyframe an alpha mask, and the decoder
  // fills no holes. Not with hole patches.
  bool alpha = false;
  std::uint32_t fps_num = 30, fps_den = 1;
  int zstd_level = 19;  // block lists
  // Predicted keyframes (bitstream 2.2, with planar_geometry): a keyframe may
  // be coded as a residual against the previous one drawn to its camera,
  // where that costs less at the keyframe codec's rate-distortion slope.
  // Every intra_every-th keyframe at least is intra, so a seek decodes at
  // most intra_every keyframes per source node; 1 (or 0): all intra.
  int intra_every = 8;
  // Frame residuals (bitstream 2.2, lossy keyframes, no alpha, no size
  // target): an in-between's error against its synthesis (and patch), coded
  // by the keyframe codec at the keyframes' quality or coarser, sent where it
  // saves more squared error than residual_lambda times the keyframe codec's
  // rate-distortion slope times its bits.
  bool frame_residuals = true;
  double residual_lambda = 1.0;
  // A quality target (dB, 0: none): the lowest keyframe quality (which sets
  // the residuals' too) whose stream, as a decoder will show it, reaches this
  // RGB PSNR over the whole sequence. Needs lossy keyframes and no size target.
  double target_psnr = 0;
  // Explicit keyframe positions (--keyframes): increasing, from 0 to the
  // last frame; they replace keyint and the planners. Empty: by keyint, or,
  // when the source has frames that were not rendered, the rendered frames.
  std::vector<std::size_t> keyframes;
  // Frames that were not rendered (issue 18): with on_missing_pixels, each
  // such in-between's pixels that morphing cannot make, judged on the
  // stream as coded: holes (no block reached them), pixels both sources see
  // that differ by more than disagreement_levels in some channel (view-
  // dependent shading, or a surface one source sees wrongly), and, where the
  // frame's depth is known, surfaces neither keyframe sees.
  std::function<void(std::size_t frame, const MissingPixels&)> on_missing_pixels;
  int disagreement_levels = 24;
  // Pixels rendered after encoding (FrameSource::sent_pixels) are coded
  // without loss where true; otherwise losslessly or by AV1, whichever costs
  // less at the residuals' exchange rate.
  bool exact_sent_pixels = false;
};

// What the encoder needs of the input, frame by frame.
struct FrameSource {
  std::size_t frame_count = 0;
  int width = 0, height = 0;
  std::function<Camera(std::size_t)> camera;
  // Colour and depth of a frame that becomes a keyframe (with
  // SequenceSettings::alpha: depth kTransparentDepth and colour 0 where the
  // pixel is not part of the object).
  std::function<void(std::size_t, RgbImage&, DepthImage&)> load;
  // Lattice position of a frame, for the informative node record.
  std::function<std::pair<int, int>(std::size_t)> lattice;
  // Whether a frame's colour was rendered (empty: every frame's was). A
  // frame that was not is only a camera: it cannot be a keyframe, the
  // encoder never loads it, and no PSNR counts it.
  std::function<bool(std::size_t)> rendered;
  // Pixels of a frame that was not rendered, rendered afterwards (the
  // missing pixels): `color` holds them where `mask` is nonzero. False when
  // the frame has none. Empty: no frame has any.
  std::function<bool(std::size_t, RgbImage& color, std::vector<std::uint8_t>& mask)> sent_pixels;
  // The depth of a frame that was not rendered, where a cheap pass gave it
  // (planar, as `load` gives it); false when there is none. Empty: none has.
  std::function<bool(std::size_t, DepthImage&)> depth_only;
};

struct SequenceStats {
  std::size_t frames = 0, keyframes = 0, faces = 0;
  std::size_t bytes_total = 0, bytes_keyframes = 0, bytes_maps = 0, bytes_holes = 0, bytes_other = 0;
  // Of bytes_keyframes: the NODE chunks of predicted keyframes; and what
  // every keyframe would have cost intra (payloads), for comparison.
  std::size_t bytes_predicted_keyframes = 0, bytes_intra_equivalent = 0;
  std::size_t predicted_keyframes = 0;
  std::size_t bytes_residuals = 0, residual_frames = 0;  // RESD chunks, and the frames that have one
  std::size_t blocks = 0, block_pixels = 0, quadratic_blocks = 0, projective_faces = 0;
  std::size_t planar_faces = 0, geometry_blocks = 0;
  std::size_t priority_violations = 0;
  std::size_t patched_frames = 0, patch_tiles = 0, patch_candidates = 0;
  double rd_lambda = 0;  // the keyframe codec's slope: squared error per bit
  // The sequence's slope at the keyframe quality (squared error per bit, over
  // every frame), which frame residuals are priced at (times residual_lambda).
  double residual_rd_lambda = 0;
  std::size_t arcs_tried = 0;  // by the keyframe planner
  int keyframe_quality = -1;   // the AV1 quality used (-1: lossless)
  bool target_met = true;      // with target_bytes: false when even quality 0 is larger; with
                               // target_psnr: false when even quality 100 falls short
  // The stream's RGB PSNR against the input as the encoder computed it (every
  // frame as a decoder shows it); NaN when the in-betweens were not synthesised.
  double encoder_psnr = 0;
  // Frames whose colour was rendered; and, of the others, the frames given
  // sent pixels, those pixels, and the RESD chunks that carry them (also in
  // bytes_residuals and residual_frames).
  std::size_t rendered_frames = 0, sent_pixel_frames = 0, sent_pixels = 0, bytes_sent_pixels = 0;
  std::size_t missing_pixels = 0;  // with on_missing_pixels: summed over its frames
  double seconds = 0;
  std::vector<std::size_t> keyframe_indices;
};

using EncodeProgress = std::function<void(std::size_t done, std::size_t total)>;

std::vector<std::size_t> keyframe_positions(std::size_t frame_count, int keyint);

std::vector<std::uint8_t> encode_sequence(const FrameSource& source, const SequenceSettings& settings,
                                          SequenceStats& stats, const EncodeProgress& progress = {});

}  // namespace mm::enc
