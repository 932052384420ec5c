#include "common/motion_blur.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace mm::cli {
namespace {

constexpr std::uint32_t kTOne = 65536;

// Where a face frame's face starts and ends, seen from a neighbouring node
// frame: the node is the face's t = 0 end if it comes before the face's
// frames, t = 1 after them (how mmenc numbers an arc's nodes).
struct Instant {
  bool is_view = false;
  std::uint32_t frame = 0;  // when !is_view
  std::uint32_t face = 0, t = 0;
};

Instant instant_at(MmdecContext* ctx, const MmdecStreamInfo& info, double p) {
  p = std::clamp(p, 0.0, double(info.frame_count - 1));
  const auto j = std::uint32_t(std::floor(p));
  const double f = p - j;
  MmdecFrameInfo a, b;
  mmdec_get_frame_info(ctx, j, &a);
  if (f == 0 || j + 1 >= info.frame_count) return {false, j, 0, 0};
  mmdec_get_frame_info(ctx, j + 1, &b);
  auto lerp = [f](double ta, double tb) { return std::uint32_t(std::lround(ta + (tb - ta) * f)); };
  if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_FACE && a.ref_id == b.ref_id)
    return {true, 0, a.ref_id, lerp(a.t, b.t)};
  if (a.kind == MMDEC_FRAME_NODE && b.kind == MMDEC_FRAME_FACE) return {true, 0, b.ref_id, lerp(0, b.t)};
  if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_NODE) return {true, 0, a.ref_id, lerp(a.t, kTOne)};
  return {false, f < 0.5 ? j : j + 1, 0, 0};
}

// The face that spans frames j .. j + 1 and its t at both ends; false when
// none does (two node frames in a row, or past the stream's ends).
bool face_between(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t j, std::uint32_t& face,
                  std::uint32_t& ta, std::uint32_t& tb) {
  if (j + 1 >= info.frame_count) return false;
  MmdecFrameInfo a, b;
  mmdec_get_frame_info(ctx, j, &a);
  mmdec_get_frame_info(ctx, j + 1, &b);
  if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_FACE && a.ref_id == b.ref_id) {
    face = a.ref_id, ta = a.t, tb = b.t;
    return true;
  }
  if (a.kind == MMDEC_FRAME_NODE && b.kind == MMDEC_FRAME_FACE) {
    face = b.ref_id, ta = 0, tb = b.t;
    return true;
  }
  if (a.kind == MMDEC_FRAME_FACE && b.kind == MMDEC_FRAME_NODE) {
    face = a.ref_id, ta = a.t, tb = kTOne;
    return true;
  }
  return false;
}

// The motion extent of face `face` from ta to tb; 0 if it cannot be measured
// (the view is then drawn as a still one would be).
double extent(MmdecContext* ctx, std::uint32_t face, std::uint32_t ta, std::uint32_t tb) {
  double pixels = 0;
  return mmdec_motion_extent(ctx, face, ta, tb, &pixels) < 0 ? 0 : pixels;
}

}  // namespace

int adaptive_sub_frames(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t frame,
                        const AdaptiveBlur& rule, double* largest) {
  double d = 0;
  std::uint32_t face = 0, ta = 0, tb = 0;
  // The first half of the exposure lies between frames frame - 1 and frame,
  // the second between frame and frame + 1; each is half of that span in t.
  if (frame > 0 && face_between(ctx, info, frame - 1, face, ta, tb))
    d += extent(ctx, face, std::uint32_t(std::lround((double(ta) + tb) / 2)), tb);
  if (face_between(ctx, info, frame, face, ta, tb))
    d += extent(ctx, face, ta, std::uint32_t(std::lround((double(ta) + tb) / 2)));
  if (largest) *largest = d;
  const double n = std::ceil(d / std::max(rule.step_px, 1e-3) - 1e-9);
  return int(std::clamp(n, 1.0, double(std::max(1, rule.max_n))));
}

bool motion_blurred_frame(MmdecContext* ctx, const MmdecStreamInfo& info, std::uint32_t frame, int n,
                          RgbImage& out, std::string& error) {
  std::vector<std::uint32_t> sum(std::size_t(info.width) * info.height * 3, 0);
  for (int j = 0; j < n; ++j) {
    const Instant at = instant_at(ctx, info, double(frame) - 0.5 + (j + 0.5) / n);
    MmdecPicture pic;
    const int r =
        at.is_view ? mmdec_synthesize(ctx, at.face, at.t, &pic) : mmdec_decode_frame(ctx, at.frame, &pic);
    if (r < 0) {
      error = mmdec_last_error(ctx);
      return false;
    }
    for (std::uint32_t y = 0; y < pic.height; ++y) {
      const std::uint8_t* row = pic.data + std::ptrdiff_t(y) * pic.stride;
      std::uint32_t* s = &sum[std::size_t(y) * pic.width * 3];
      for (std::size_t i = 0; i < std::size_t(pic.width) * 3; ++i) s[i] += row[i];
    }
    mmdec_picture_unref(&pic);
  }
  out = RgbImage(int(info.width), int(info.height));
  const auto count = std::uint32_t(n);
  for (std::size_t i = 0; i < sum.size(); ++i) out.pixels[i] = std::uint8_t((sum[i] + count / 2) / count);
  return true;
}

}  // namespace mm::cli
