// Rendering less (issue 18): which frames to render in full, and which pixels
// of the others. A renderer knows every frame's camera, and a cheap depth-only
// pass gives every frame's depth; from those alone the planner names the
// keyframes to render in full so that the in-betweens can be morphed from
// them, and predicts per in-between the pixels neither neighbouring keyframe
// sees (rendered separately later). An arc from keyframe k to keyframe b then
// costs one full keyframe plus the unseen pixels of its in-betweens, and the
// planner picks the arcs that render the fewest pixels per frame.
//
// Floating point throughout: this is an encoder-side estimate, not part of the
// normative decoding process.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "mm/common/camera.h"
#include "mm/common/image.h"

namespace mm::enc {

// A view whose surfaces may be seen: planar depth (kSkyDepth = +inf for sky,
// kTransparentDepth for no surface) and its camera. Not owned.
struct DepthView {
  const DepthImage* depth = nullptr;
  Camera camera;
};

struct VisibilityOptions {
  // A point counts as seen by a source when the source's surface there has
  // the point's depth in the source's camera within this share (compared as
  // disparity, 1 / depth).
  double depth_tolerance = 0.01;
  // Evaluate one pixel per sample_step x sample_step block (its centre pixel)
  // and give the whole block its answer: the time falls with the square of
  // the step, and counts stay in full-resolution pixels.
  int sample_step = 1;
};

// `unseen` (width * height, row-major) becomes 1 where no source sees the
// target's pixel, else 0.
//
// With the target's own depth (exact): each target pixel centre is taken back
// to its 3D point and projected into every source; it is seen if it lands
// inside a source image where the source's surface is the point itself: one of
// the 2x2 source pixels around the landing position (robust at edges), its
// disparity continued to the landing position along its own plane, matches the
// point's disparity within the tolerance. (Disparity is affine in the image on
// a plane, so a plane seen at a grazing angle, whose depth changes faster per
// pixel than any tolerance, still matches; the slope is taken from the side
// of the pixel that continues its plane, so a crease or an edge beside it does
// not bend it.) A sky pixel is seen where its direction lands inside a source
// on sky; a transparent target pixel (no surface) is never unseen. A feature
// thinner than a pixel that falls between a source's pixel centres is unseen:
// the source has no sample of it.
//
// Without it (target_depth == nullptr): every source is forward-splatted into
// the target as a mesh of its pixels' footprints; what no footprint covers is
// unseen. Each source pixel is a quad between its corners, each corner at the
// mean target position of the adjacent source pixels on the same surface
// there: neighbours share their corners (no cracks on a plane seen at a slant)
// unless the disparity steps between them by more than 1% and by more than
// twice the step beside it on their line, and they land more than 1 px apart:
// that leaves the disocclusion of a depth edge uncovered. Sky pixels splat by
// direction.
// Without the target's depth, a target surface that every source misses but
// that lies in front of something a source sees is not detected, and a small
// depth step next to a steep slope is taken for one surface.
//
// Throws std::invalid_argument for a source without depth, a target depth of
// another size, or a non-positive size or sample step.
void unseen_pixels(const DepthImage* target_depth, const Camera& target, int width, int height,
                   const std::vector<DepthView>& sources, const VisibilityOptions& options,
                   std::vector<std::uint8_t>& unseen);

struct RenderPlanSettings {
  // The longest arc, frames. Frames at the start of an arc that show exactly
  // keyframe k's view (a camera standing still) do not count: a still camera
  // needs no keyframe until it moves.
  int max_keyint = 64;
  VisibilityOptions visibility;
};

struct RenderPlan {
  std::vector<std::size_t> keyframes;  // increasing, first 0, last frame_count - 1
  std::vector<std::size_t> unseen;     // per frame: predicted unseen pixels (0 for keyframes)
  std::size_t pixels_to_render = 0;    // keyframes * width * height + sum(unseen)
  std::size_t visibility_passes = 0;   // unseen_pixels calls made
};

// Plans the renders of frames 0 .. frame_count - 1 of width x height.
// camera(i) is frame i's camera and depth(i) its planar depth (read when
// needed; only the frames of the arcs being tried are held, so memory grows
// with max_keyint, not with the sequence).
//
// From each keyframe k the next keyframe b minimises the pixels rendered per
// frame, (width * height + sum over k < f < b of unseen(f | k, b)) / (b - k):
// lengths 1, 2, 4, ... while that keeps falling, then a bracketing search
// around the best (O(log max_keyint) arcs, each one pass per in-between, so
// O(max_keyint log max_keyint) passes per keyframe). The bracket assumes one
// minimum; where the cost per frame has several, it may keep a nearby one (a
// few per cent above the best). Each arc is chosen greedily from its start.
// A keyframe whose camera stays still for the next frames moves to the last of
// them (the same view, a longer arc), and frames with a keyframe's very camera
// have 0 unseen without a pass (the scene is static, as everywhere in the
// codec). progress(done, total) after each keyframe, in frames.
//
// Throws std::invalid_argument when `depth` is empty (without depth fixed
// spacing cannot be improved on), or on a bad size or setting.
RenderPlan plan_renders(std::size_t frame_count, int width, int height,
                        const std::function<Camera(std::size_t)>& camera,
                        const std::function<DepthImage(std::size_t)>& depth,
                        const RenderPlanSettings& settings,
                        const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace mm::enc
