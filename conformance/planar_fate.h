// What becomes of a planar block (motion_model 2) in a view: drawn, or not
// drawn and why. The conformance generator uses it to check that each
// hand-made 2.0 stream shows what it claims, and the coverage test
// (tests/conformance_test.cpp) to require every reason somewhere in the
// suite. The reasons are found again here from the same fixed-point steps as
// core::planar_warp and core::place_planar (which only say drawn or not), and
// checked against them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/core/block_mover.h"
#include "mm/core/planar_block.h"

namespace mm::conformance {

enum class PlanarFate {
  drawn,           // inside the frame
  drawn_clipped,   // drawn, its parallelogram partly outside the frame
  drawn_shrunk,    // drawn smaller than the source by more than 2 along an axis
  behind_camera,   // a point with q2 <= 0
  far_out,         // a point beyond 2^26 px
  stretched,       // a span beyond 16 x
  folded,          // det <= 0
  shrunk_too_far,  // |U| beyond 2^20 (more than 16 source px per px)
  outside_frame,   // lands wholly outside the frame
};

inline const char* fate_name(PlanarFate f) {
  switch (f) {
    case PlanarFate::drawn: return "drawn";
    case PlanarFate::drawn_clipped: return "drawn, partly outside the frame";
    case PlanarFate::drawn_shrunk: return "drawn, shrunk";
    case PlanarFate::behind_camera: return "not drawn: behind the camera";
    case PlanarFate::far_out: return "not drawn: far out of range";
    case PlanarFate::stretched: return "not drawn: stretched beyond 16x";
    case PlanarFate::folded: return "not drawn: folded";
    case PlanarFate::shrunk_too_far: return "not drawn: shrunk beyond |U| <= 2^20";
    case PlanarFate::outside_frame: return "not drawn: outside the frame";
  }
  return "?";
}

inline std::int64_t abs64(std::int64_t v) {
  return v < 0 ? -v : v;
}

// Block `b` of a width x height source seen through `p` in a frame of the
// same size.
inline PlanarFate planar_fate(const bs::Block& b, int width, int height, const bs::ProjectiveParams& p) {
  const std::int64_t size = std::int64_t(1) << b.size_log2;
  const std::int64_t x1 = std::min<std::int64_t>(b.x + size, width),
                     y1 = std::min<std::int64_t>(b.y + size, height);
  const std::int64_t ax = (b.x + x1) * 8, ay = (b.y + y1) * 8, hx = (x1 - b.x) * 8, hy = (y1 - b.y) * 8;
  const std::int64_t px[5] = {ax, ax + hx, ax - hx, ax, ax}, py[5] = {ay, ay, ay, ay + hy, ay - hy};
  std::int64_t ox[5], oy[5];
  bool behind = false, far = false;
  for (int k = 0; k < 5; ++k) {
    const std::int64_t d = bs::plane_disparity(b.disparity, b.gradient_x, b.gradient_y, ax, ay, px[k], py[k]);
    std::int64_t q[3];
    for (int i = 0; i < 3; ++i)
      q[i] = p.m[3 * i] * px[k] + p.m[3 * i + 1] * py[k] + p.m[3 * i + 2] * bs::kOffsetOne + p.e[i] * d;
    if (q[2] <= 0) {
      behind = true;
      continue;
    }
    ox[k] = bs::floor_div(2 * bs::kOffsetOne * q[0] + q[2], 2 * q[2]);
    oy[k] = bs::floor_div(2 * bs::kOffsetOne * q[1] + q[2], 2 * q[2]);
    const std::int64_t lim = std::int64_t(1) << 30;
    if (ox[k] < -lim || ox[k] > lim || oy[k] < -lim || oy[k] > lim) far = true;
  }
  core::PlanarWarp w;
  const bool warped = core::planar_warp(b, width, height, p, w);
  PlanarFate fate = PlanarFate::drawn;
  if (behind) {
    fate = PlanarFate::behind_camera;
  } else if (far) {
    fate = PlanarFate::far_out;
  } else {
    const std::int64_t sxx = ox[1] - ox[2], sxy = oy[1] - oy[2], syx = ox[3] - ox[4], syy = oy[3] - oy[4];
    const std::int64_t lx = 2 * core::kMaxStretch * hx, ly = 2 * core::kMaxStretch * hy;
    if (abs64(sxx) > lx || abs64(sxy) > lx || abs64(syx) > ly || abs64(syy) > ly)
      fate = PlanarFate::stretched;
    else if (sxx * syy - syx * sxy <= 0)
      fate = PlanarFate::folded;
  }
  if ((fate == PlanarFate::drawn) != warped)
    throw std::logic_error("planar_fate disagrees with core::planar_warp");
  if (!warped) return fate;
  bs::Block placed_block = b;
  core::PlacedBlock placed;
  const bool drawn = core::place_planar(placed_block, width, height, p, false, width, height, placed);
  // The inverse map's entries, as place_planar rounds them.
  const auto round_div = [](std::int64_t n, std::int64_t d) { return bs::floor_div(2 * n + d, 2 * d); };
  const std::int64_t sx = 2 * w.half_x, sy = 2 * w.half_y;
  const std::int64_t u[4] = {
      round_div((sx * w.span_yy) << 16, w.det), round_div(-(sx * w.span_yx) << 16, w.det),
      round_div(-(sy * w.span_xy) << 16, w.det), round_div((sy * w.span_xx) << 16, w.det)};
  std::int64_t most = 0;
  for (std::int64_t v : u) most = std::max(most, abs64(v));
  if (most > core::kMaxSourceStep) {
    if (drawn) throw std::logic_error("planar_fate: a block shrunk beyond the bound was drawn");
    return PlanarFate::shrunk_too_far;
  }
  if (!drawn) return PlanarFate::outside_frame;
  // The parallelogram's extent (1/16 px) against the frame's.
  const std::int64_t ex = abs64(w.span_xx) + abs64(w.span_yx), ey = abs64(w.span_xy) + abs64(w.span_yy);
  if (2 * w.p0x - ex < 0 || 2 * w.p0x + ex > 32 * std::int64_t(width) || 2 * w.p0y - ey < 0 ||
      2 * w.p0y + ey > 32 * std::int64_t(height))
    return PlanarFate::drawn_clipped;
  if (most > 2 * (std::int64_t(1) << 16)) return PlanarFate::drawn_shrunk;
  return PlanarFate::drawn;
}

}  // namespace mm::conformance
