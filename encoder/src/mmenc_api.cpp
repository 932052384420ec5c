// The C API of the encoder (encoder/include/mmenc/mmenc.h): the caller's
// arrays as an mm::enc::FrameSource, mm::enc::encode_sequence over it, every
// exception turned into an error code and a message.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mm/encoder/sequence_encoder.h"
#include "mmenc/mmenc.h"

namespace {

constexpr std::uint32_t kMaxSide = 16384;  // the format's limit (mmenc refuses larger frames)

// An input or settings problem: MMENC_ERR(EINVAL) with this message.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void write_error(char* error, std::size_t error_size, const std::string& message) {
  if (!error || error_size == 0) return;
  const std::size_t n = std::min(message.size(), error_size - 1);
  std::memcpy(error, message.data(), n);
  error[n] = '\0';
}

// The settings of mmenc with no options (tools/mmenc_options.cpp).
MmencSettings defaults() {
  MmencSettings s;
  std::memset(&s, 0, sizeof s);
  s.size = sizeof s;
  s.quality = 80;
  s.keyint = MMENC_KEYINT_AUTO;
  s.lossless = 0;
  s.threshold = 1.0;
  s.psnr_target = 35.0;
  s.max_keyint = 64;
  s.speed = 6;
  s.fps_num = 30;
  s.fps_den = 1;
  s.hole_patches = 0;
  return s;
}

// The caller's settings over the defaults: only the bytes its `size` covers.
MmencSettings read_settings(const MmencSettings* in) {
  MmencSettings s = defaults();
  if (!in) return s;
  if (in->size < sizeof(std::uint32_t))
    throw InputError("MmencSettings.size is " + std::to_string(in->size) +
                     ": fill the settings with mmenc_default_settings()");
  const std::size_t n = std::min<std::size_t>(in->size, sizeof s);
  std::memcpy(&s, in, n);
  s.size = sizeof s;
  if (n >= offsetof(MmencSettings, reserved) + sizeof s.reserved)
    for (std::uint32_t r : s.reserved)
      if (r != 0) throw InputError("MmencSettings.reserved must be zero");
  return s;
}

// mmenc's option parsing (parse_rates + fill_settings), for the fields the C
// API has; everything else keeps mmenc's defaults.
mm::enc::SequenceSettings sequence_settings(const MmencSettings& s) {
  if (s.quality < 0 || s.quality > 100)
    throw InputError("quality " + std::to_string(s.quality) + " is outside 0..100");
  if (s.keyint < MMENC_KEYINT_RD)
    throw InputError("keyint " + std::to_string(s.keyint) + " is not a positive number, auto (0) or rd (-1)");
  if (!(s.threshold > 0) || !std::isfinite(s.threshold))
    throw InputError("threshold " + num(s.threshold) + " is not a positive number of pixels");
  if (!std::isfinite(s.psnr_target)) throw InputError("psnr_target " + num(s.psnr_target) + " is not finite");
  if (s.max_keyint < 1) throw InputError("max_keyint " + std::to_string(s.max_keyint) + " is below 1");
  if (s.speed < 0 || s.speed > 9) throw InputError("speed " + std::to_string(s.speed) + " is outside 0..9");
  if (s.fps_num == 0 || s.fps_den == 0)
    throw InputError("frame rate " + std::to_string(s.fps_num) + "/" + std::to_string(s.fps_den) +
                     " has a zero term");

  mm::enc::SequenceSettings out;
  out.fps_num = s.fps_num;
  out.fps_den = s.fps_den;
  if (s.keyint <= 0) {
    out.adaptive_keyframes = true;
    out.rd_keyframes = s.keyint == MMENC_KEYINT_RD;
  } else {
    out.keyint = s.keyint;
  }
  // fill_settings with mmenc's defaults: --motion planar, --max-block 32,
  // --geometry-block 128, --quadratic-tolerance 0.25, --psnr-drop 4,
  // --quadtree threshold, bilinear resampling.
  out.psnr_target = s.psnr_target;
  out.psnr_drop = 4.0;
  out.max_keyint = s.max_keyint;
  out.arc.threshold_px = s.threshold;
  out.arc.allow_quadratic = true;
  out.arc.quadratic_tolerance_px = 0.25;
  out.planar_geometry = true;
  out.arc.motion_model = -1;
  out.arc.max_block_log2 = 5;
  out.geometry_max_block_log2 = 7;
  out.keyframe.lossless = s.lossless != 0;
  out.keyframe.quality = s.quality;
  out.keyframe.speed = s.speed;
  out.bilinear = true;
  out.hole_patches = s.hole_patches != 0;
  out.rd_quadtree = false;
  out.map_lambda = 1.0;
  out.patch_lambda = 1.0;
  out.patch_any_tile = false;
  out.alpha = false;
  return out;
}

// Validates one camera (spec.md 2.2) and converts it; `i` names the frame.
mm::Camera camera_of(const MmencCamera& c, std::uint32_t i) {
  const std::string where = "camera of frame " + std::to_string(i) + ": ";
  const double k[4] = {c.fx, c.fy, c.cx, c.cy};
  const char* names[4] = {"fx", "fy", "cx", "cy"};
  for (int j = 0; j < 4; ++j)
    if (!std::isfinite(k[j]))
      throw InputError(where + names[j] + " is " + num(k[j]) + ", not a finite number");
  if (!(c.fx > 0) || !(c.fy > 0))
    throw InputError(where + "focal lengths must be positive (fx " + num(c.fx) + ", fy " + num(c.fy) + ")");
  for (int j = 0; j < 12; ++j)
    if (!std::isfinite(c.cam_to_world[j]))
      throw InputError(where + "cam_to_world[" + std::to_string(j / 4) + "][" + std::to_string(j % 4) +
                       "] is " + num(c.cam_to_world[j]) + ", not a finite number");
  mm::Camera cam;
  cam.k = {c.fx, c.fy, c.cx, c.cy};
  glm::dmat4 m(1.0);
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) m[col][r] = c.cam_to_world[r * 4 + col];  // GLM: [column][row]
  // As the transforms.json reader: a rigid pose or nothing.
  const glm::dmat3 rot(m);
  const double det = glm::determinant(rot);
  if (std::abs(det) < 1e-6)
    throw InputError(where + "cam_to_world rotation is singular (det " + num(det) + ")");
  const glm::dmat3 err = glm::transpose(rot) * rot - glm::dmat3(1.0);
  double max_err = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) max_err = std::max(max_err, std::abs(err[a][b]));
  if (max_err > 1e-3)
    throw InputError(where + "cam_to_world rotation is not orthonormal (max |R^T R - I| = " + num(max_err) +
                     ")");
  if (det < 0) throw InputError(where + "cam_to_world rotation is a reflection (det " + num(det) + ")");
  cam.cam_to_world = m;
  return cam;
}

// Every depth sample > 0 and finite, or +inf (sky).
void check_depth(const float* d, std::size_t w, std::size_t h, std::uint32_t frame) {
  for (std::size_t i = 0; i < w * h; ++i) {
    const float v = d[i];
    if (v > 0 && v <= std::numeric_limits<float>::infinity()) continue;  // positive, finite or +inf
    std::string what = std::isnan(v) ? std::string("NaN depth") : "depth " + num(double(v));
    throw InputError("depth of frame " + std::to_string(frame) + ": " + what + " at pixel (" +
                     std::to_string(i % w) + ", " + std::to_string(i / w) +
                     "); depth must be > 0, or +inf for background");
  }
}

std::vector<std::uint8_t> encode(const MmencSettings* in, std::uint32_t width, std::uint32_t height,
                                 std::uint32_t frame_count, const std::uint8_t* const* rgb,
                                 const float* const* depth, const MmencCamera* cameras) {
  const MmencSettings s = read_settings(in);
  mm::enc::SequenceSettings settings = sequence_settings(s);
  if (width == 0 || height == 0)
    throw InputError("frames of " + std::to_string(width) + "x" + std::to_string(height) + " are empty");
  if (width > kMaxSide || height > kMaxSide)
    throw InputError("frames of " + std::to_string(width) + "x" + std::to_string(height) +
                     " exceed the format's 16384 limit");
  if (frame_count == 0) throw InputError("a sequence needs at least one frame");
  if (frame_count > (1u << 24)) throw InputError("more than 2^24 frames");
  if (!rgb || !depth || !cameras) throw InputError("rgb, depth and cameras must not be NULL");

  std::vector<mm::Camera> cams(frame_count);
  for (std::uint32_t i = 0; i < frame_count; ++i) {
    if (!rgb[i]) throw InputError("rgb[" + std::to_string(i) + "] is NULL");
    if (!depth[i]) throw InputError("depth[" + std::to_string(i) + "] is NULL");
    cams[i] = camera_of(cameras[i], i);
  }
  // Depth is checked up front (not when the encoder loads a keyframe), so
  // bad input fails before any encoding work, whichever frames become keyframes.
  for (std::uint32_t i = 0; i < frame_count; ++i) check_depth(depth[i], width, height, i);

  mm::enc::FrameSource source;
  source.frame_count = frame_count;
  source.width = int(width);
  source.height = int(height);
  source.camera = [&cams](std::size_t i) { return cams.at(i); };
  source.load = [&, width, height](std::size_t i, mm::RgbImage& color, mm::DepthImage& d) {
    const std::size_t n = std::size_t(width) * height;
    color = mm::RgbImage(int(width), int(height));
    std::memcpy(color.pixels.data(), rgb[i], 3 * n);
    d = mm::DepthImage(int(width), int(height));
    std::memcpy(d.values.data(), depth[i], n * sizeof(float));
  };
  // No lattice: the node records' informative lattice position stays unset,
  // as for mmenc's input without lattice_index.
  mm::enc::SequenceStats stats;
  return mm::enc::encode_sequence(source, settings, stats);
}

}  // namespace

extern "C" {

const char* mmenc_version(void) {
  return MMENC_VERSION_STRING;
}

void mmenc_default_settings(MmencSettings* s) {
  if (!s) return;
  *s = defaults();
}

int mmenc_encode(const MmencSettings* s, uint32_t width, uint32_t height, uint32_t frame_count,
                 const uint8_t* const* rgb, const float* const* depth, const MmencCamera* cameras,
                 uint8_t** out_bytes, size_t* out_size, char* error, size_t error_size) {
  if (out_bytes) *out_bytes = nullptr;
  if (out_size) *out_size = 0;
  write_error(error, error_size, "");
  try {
    if (!out_bytes || !out_size) throw InputError("out_bytes and out_size must not be NULL");
    const std::vector<std::uint8_t> stream = encode(s, width, height, frame_count, rgb, depth, cameras);
    auto* bytes = static_cast<std::uint8_t*>(std::malloc(std::max<std::size_t>(stream.size(), 1)));
    if (!bytes) throw std::bad_alloc();
    if (!stream.empty()) std::memcpy(bytes, stream.data(), stream.size());
    *out_bytes = bytes;
    *out_size = stream.size();
    return 0;
  } catch (const InputError& e) {
    write_error(error, error_size, e.what());
    return MMENC_ERR(EINVAL);
  } catch (const std::invalid_argument& e) {  // the encoder's own checks of its input
    write_error(error, error_size, e.what());
    return MMENC_ERR(EINVAL);
  } catch (const std::bad_alloc&) {
    write_error(error, error_size, "out of memory");
    return MMENC_ERR(ENOMEM);
  } catch (const std::exception& e) {
    write_error(error, error_size, std::string("encoder failed: ") + e.what());
    return MMENC_ERR(EIO);
  } catch (...) {
    write_error(error, error_size, "encoder failed: unknown exception");
    return MMENC_ERR(EIO);
  }
}

void mmenc_free(uint8_t* bytes) {
  std::free(bytes);
}

const char* mmenc_error_string(int error) {
  switch (error) {
    case 0: return "success";
    case MMENC_ERR(EINVAL): return "invalid argument";
    case MMENC_ERR(ENOMEM): return "out of memory";
    case MMENC_ERR(EIO): return "encoder failed";
    default: return "unknown error";
  }
}

}  // extern "C"
