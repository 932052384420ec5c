#include "input/sequence_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <tuple>

#include "io/image_io.h"

namespace mm::input {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Prefix for every message: "<json path>: " or "<json path>: frame <i>: ".
class Context {
 public:
  Context(const fs::path& json_path, std::optional<std::size_t> frame) : prefix_(json_path.string() + ": ") {
    if (frame) prefix_ += "frame " + std::to_string(*frame) + ": ";
  }
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(prefix_ + problem); }
  const std::string& prefix() const { return prefix_; }

 private:
  std::string prefix_;
};

std::string quoted(const std::string& key) {
  return "\"" + key + "\"";
}

// Shortest readable form: a tiny determinant shows as 1e-09, not 0.000000.
std::string num(double d) {
  std::ostringstream s;
  s << d;
  return s.str();
}

std::string size_string(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

double finite_number(const json& value, const std::string& key, const Context& ctx) {
  if (!value.is_number()) ctx.fail("field " + quoted(key) + " is not a number");
  const double d = value.get<double>();
  // nlohmann turns out-of-range literals such as 1e999 into inf.
  if (!std::isfinite(d)) ctx.fail("field " + quoted(key) + " is not finite");
  return d;
}

double positive_number(const json& value, const std::string& key, const Context& ctx) {
  const double d = finite_number(value, key, ctx);
  if (d <= 0) ctx.fail("field " + quoted(key) + " must be positive, is " + num(d));
  return d;
}

int integer(const json& value, const std::string& key, const Context& ctx, int min_value) {
  const double d = finite_number(value, key, ctx);
  if (d != std::floor(d) || d > double(std::numeric_limits<int>::max()))
    ctx.fail("field " + quoted(key) + " is not an integer");
  if (d < min_value) ctx.fail("field " + quoted(key) + " must be at least " + std::to_string(min_value));
  return static_cast<int>(d);
}

// A per-camera field: the frame's own value overrides the top-level one. The
// error context follows the value, so a bad global names no frame.
struct Field {
  const json& value;
  const Context& ctx;
};

Field camera_field(const json& frame, const Context& frame_ctx, const json& root, const Context& root_ctx,
                   const std::string& key) {
  if (frame.contains(key)) return {frame.at(key), frame_ctx};
  if (root.contains(key)) return {root.at(key), root_ctx};
  frame_ctx.fail("missing field " + quoted(key) + " (neither in the frame nor at top level)");
}

// An image the frame names; empty when the field is absent (a frame that was
// not rendered, issue 18: only its camera is known).
fs::path file_field(const json& frame, const std::string& key, const fs::path& base, const Context& ctx) {
  if (!frame.contains(key)) return {};
  const json& v = frame.at(key);
  if (!v.is_string() || v.get<std::string>().empty())
    ctx.fail("field " + quoted(key) + " is not a non-empty string");
  const fs::path p = v.get<std::string>();
  fs::path resolved = p.is_absolute() ? p : base / p;
  // NeRF-synthetic style files name images without their extension.
  if (!fs::is_regular_file(resolved) && !resolved.has_extension() &&
      fs::is_regular_file(fs::path(resolved.string() + ".png")))
    resolved += ".png";
  // Checked here so a bad sequence fails before any frame is encoded.
  if (!fs::is_regular_file(resolved)) ctx.fail("file not found: " + resolved.string() + " (" + key + ")");
  return resolved;
}

glm::dmat4 parse_pose(const json& frame, const Context& ctx) {
  if (!frame.contains("transform_matrix")) ctx.fail("missing field \"transform_matrix\"");
  const json& rows = frame.at("transform_matrix");
  const auto bad_shape = [&] { ctx.fail("transform_matrix is not a 4x4 array of numbers"); };
  if (!rows.is_array() || rows.size() != 4) bad_shape();
  glm::dmat4 m(1.0);
  for (int r = 0; r < 4; ++r) {
    const json& row = rows.at(std::size_t(r));
    if (!row.is_array() || row.size() != 4) bad_shape();
    for (int c = 0; c < 4; ++c) {
      const json& v = row.at(std::size_t(c));
      if (!v.is_number()) bad_shape();
      // JSON lists rows; GLM indexes [column][row].
      m[c][r] = finite_number(v, "transform_matrix", ctx);
    }
  }
  const glm::dvec4 bottom(m[0][3], m[1][3], m[2][3], m[3][3]);
  if (glm::length(bottom - glm::dvec4(0, 0, 0, 1)) > 1e-6) {
    std::ostringstream s;
    s << "transform_matrix bottom row is (" << bottom.x << ", " << bottom.y << ", " << bottom.z << ", "
      << bottom.w << "), expected (0, 0, 0, 1)";
    ctx.fail(s.str());
  }
  // We reject rather than silently orthonormalise: a scaled, sheared or
  // reflected pose means the exporter got its conventions wrong, and guessing
  // the intended rotation would hide that and misplace every depth sample.
  const glm::dmat3 rot(m);
  const double det = glm::determinant(rot);
  if (std::abs(det) < 1e-6) ctx.fail("transform_matrix rotation is singular (det " + num(det) + ")");
  const glm::dmat3 err = glm::transpose(rot) * rot - glm::dmat3(1.0);
  double max_err = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) max_err = std::max(max_err, std::abs(err[c][r]));
  if (max_err > 1e-3)
    ctx.fail("transform_matrix rotation is not orthonormal (max |R^T R - I| = " + num(max_err) + ")");
  if (det < 0) ctx.fail("transform_matrix rotation is a reflection (det " + num(det) + ")");
  return m;
}

void parse_lattice_index(const json& frame, const Context& ctx, FrameInfo& info) {
  if (!frame.contains("lattice_index")) return;
  const json& v = frame.at("lattice_index");
  if (!v.is_array() || v.size() != 2) ctx.fail("field \"lattice_index\" is not [col, row]");
  info.lattice_col = integer(v.at(0), "lattice_index", ctx, 0);
  info.lattice_row = integer(v.at(1), "lattice_index", ctx, 0);
}

json parse_json_file(const fs::path& path) {
  const Context ctx(path, std::nullopt);
  if (!fs::exists(path)) ctx.fail("file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) ctx.fail("cannot open file");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    ctx.fail(std::string("invalid JSON: ") + e.what());
  }
}

}  // namespace

namespace {

SequenceInfo read_json(const fs::path& transforms_json, bool cameras_only) {
  SequenceInfo seq;
  seq.json_path = transforms_json;
  const Context root_ctx(transforms_json, std::nullopt);
  const json root = parse_json_file(transforms_json);
  if (!root.is_object()) root_ctx.fail("top level is not a JSON object");

  if (root.contains("depth_kind")) {
    const json& v = root.at("depth_kind");
    const std::string kind = v.is_string() ? v.get<std::string>() : "";
    if (kind == "planar") {
      seq.depth_kind = DepthKind::planar;
    } else if (kind == "ray") {
      seq.depth_kind = DepthKind::ray;
    } else {
      root_ctx.fail("field \"depth_kind\" must be \"planar\" or \"ray\", is " + v.dump());
    }
  }
  if (root.contains("far")) seq.far = positive_number(root.at("far"), "far", root_ctx);
  if (root.contains("depth_unit_scale_factor"))
    seq.depth_scale =
        positive_number(root.at("depth_unit_scale_factor"), "depth_unit_scale_factor", root_ctx);

  if (!root.contains("frames")) root_ctx.fail("missing field \"frames\"");
  const json& frames = root.at("frames");
  if (!frames.is_array()) root_ctx.fail("field \"frames\" is not an array");
  if (frames.empty()) root_ctx.fail("field \"frames\" is empty");

  const fs::path base = transforms_json.parent_path();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Context ctx(transforms_json, i);
    const json& frame = frames.at(i);
    if (!frame.is_object()) ctx.fail("not a JSON object");
    const auto field = [&](const std::string& key) { return camera_field(frame, ctx, root, root_ctx, key); };
    const auto has = [&](const std::string& key) { return frame.contains(key) || root.contains(key); };

    FrameInfo info;
    if (!cameras_only) {
      info.image_path = file_field(frame, "file_path", base, ctx);
      info.depth_path = file_field(frame, "depth_file_path", base, ctx);
      if (info.rendered() && info.depth_path.empty())
        ctx.fail("missing field \"depth_file_path\": a frame with colour needs its depth");
    }
    int width = 0, height = 0;
    if (cameras_only && !(has("w") && has("h"))) {
      ctx.fail("missing field \"w\" or \"h\": a camera file gives the image size");
    } else if (has("w") || has("h")) {
      const Field w = field("w"), h = field("h");
      width = integer(w.value, "w", w.ctx, 1);
      height = integer(h.value, "h", h.ctx, 1);
    } else if (info.image_path.empty() && info.depth_path.empty()) {
      ctx.fail(
          "missing fields \"file_path\" and \"w\"/\"h\": a frame that was not rendered "
          "needs the image size");
    } else {
      // NeRF-synthetic files omit the size: it is the colour image's (or,
      // for a frame whose colour was not rendered, its depth's).
      try {
        std::tie(width, height) = io::image_size(info.image_path.empty() ? info.depth_path : info.image_path);
      } catch (const io::ImageError& e) {
        ctx.fail(e.what());
      }
    }
    if (i == 0) {
      seq.width = width;
      seq.height = height;
    } else if (width != seq.width || height != seq.height) {
      // The codec encodes one image size per sequence.
      ctx.fail("image size " + size_string(width, height) + " differs from frame 0's " +
               size_string(seq.width, seq.height));
    }

    if (!has("fl_x") && has("camera_angle_x")) {
      // NeRF-synthetic / instant-ngp: horizontal field of view in radians,
      // square pixels, principal point at the centre unless given.
      const Field ax = field("camera_angle_x");
      const double angle = positive_number(ax.value, "camera_angle_x", ax.ctx);
      if (angle >= std::numbers::pi) ax.ctx.fail("field \"camera_angle_x\" must be below pi radians");
      info.camera.k.fx = 0.5 * width / std::tan(0.5 * angle);
      if (has("camera_angle_y")) {
        const Field ay = field("camera_angle_y");
        const double a = positive_number(ay.value, "camera_angle_y", ay.ctx);
        if (a >= std::numbers::pi) ay.ctx.fail("field \"camera_angle_y\" must be below pi radians");
        info.camera.k.fy = 0.5 * height / std::tan(0.5 * a);
      } else {
        info.camera.k.fy = info.camera.k.fx;
      }
    } else {
      const Field fx = field("fl_x");
      info.camera.k.fx = positive_number(fx.value, "fl_x", fx.ctx);
      info.camera.k.fy =
          has("fl_y") ? positive_number(field("fl_y").value, "fl_y", field("fl_y").ctx) : info.camera.k.fx;
    }
    info.camera.k.cx = has("cx") ? finite_number(field("cx").value, "cx", field("cx").ctx) : 0.5 * width;
    info.camera.k.cy = has("cy") ? finite_number(field("cy").value, "cy", field("cy").ctx) : 0.5 * height;
    info.camera.cam_to_world = parse_pose(frame, ctx);
    parse_lattice_index(frame, ctx, info);
    seq.frames.push_back(std::move(info));
  }
  return seq;
}

}  // namespace

SequenceInfo read_sequence(const fs::path& transforms_json) {
  return read_json(transforms_json, false);
}

SequenceInfo read_cameras(const fs::path& transforms_json) {
  return read_json(transforms_json, true);
}

namespace {

void check_size(const SequenceInfo& seq, const Context& ctx, const fs::path& path, int w, int h) {
  if (w != seq.width || h != seq.height)
    ctx.fail(path.string() + ": size mismatch: is " + size_string(w, h) + ", expected " +
             size_string(seq.width, seq.height));
}

const FrameInfo& frame_info(const SequenceInfo& seq, std::size_t index, const Context& ctx) {
  if (index >= seq.frames.size())
    ctx.fail("frame index out of range (the sequence has " + std::to_string(seq.frames.size()) + " frames)");
  return seq.frames[index];
}

// The depth file as planar depth, sky where it is 0, inf or beyond `far`.
DepthImage read_planar_depth(const SequenceInfo& seq, const FrameInfo& info, const Context& ctx) {
  if (info.depth_path.empty()) ctx.fail("no \"depth_file_path\": the frame's depth was not rendered");
  DepthImage depth;
  try {
    depth = io::read_depth(info.depth_path);
  } catch (const io::ImageError& e) {
    ctx.fail(e.what());  // already starts with the image's path
  }
  check_size(seq, ctx, info.depth_path, depth.width, depth.height);
  const Intrinsics& k = info.camera.k;
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      float& value = depth.at(x, y);
      const double d = double(value) * seq.depth_scale;
      const auto pixel_fail = [&](const std::string& what) {
        std::ostringstream s;
        s << info.depth_path.string() << ": " << what << " at pixel (" << x << ", " << y << ")";
        ctx.fail(s.str());
      };
      if (std::isnan(d)) pixel_fail("NaN depth");
      if (d < 0) pixel_fail("negative depth " + num(d));
      if (d == 0 || std::isinf(d)) {
        value = kSkyDepth;
        continue;
      }
      double z = d;
      if (seq.depth_kind == DepthKind::ray) {
        // Ray length to planar depth through the pixel centre (camera.h).
        const double a = (x + 0.5 - k.cx) / k.fx;
        const double b = (y + 0.5 - k.cy) / k.fy;
        z = d / std::sqrt(a * a + b * b + 1.0);
      }
      // `far` is a planar clip distance, like a renderer's clip_end.
      value = z > seq.far ? kSkyDepth : static_cast<float>(z);
    }
  }
  return depth;
}

}  // namespace

FrameData load_frame(const SequenceInfo& seq, std::size_t index, bool alpha) {
  const Context ctx(seq.json_path, index);
  const FrameInfo& info = frame_info(seq, index, ctx);
  if (info.image_path.empty()) ctx.fail("no \"file_path\": the frame's colour was not rendered");

  FrameData out;
  try {
    if (alpha) {
      if (!io::read_rgba8(info.image_path, out.color, out.alpha))
        ctx.fail(info.image_path.string() + ": the image has no alpha channel");
    } else {
      out.color = io::read_rgb8(info.image_path);
    }
  } catch (const io::ImageError& e) {
    ctx.fail(e.what());  // already starts with the image's path
  }
  check_size(seq, ctx, info.image_path, out.color.width, out.color.height);
  out.depth = read_planar_depth(seq, info, ctx);
  // Not part of the object: never tracked, shown as nothing.
  for (std::size_t i = 0; i < out.alpha.size(); ++i)
    if (out.alpha[i] == 0) {
      out.depth.values[i] = kTransparentDepth;
      std::fill_n(&out.color.pixels[3 * i], 3, std::uint8_t{0});
    }
  return out;
}

DepthImage load_depth(const SequenceInfo& seq, std::size_t index) {
  const Context ctx(seq.json_path, index);
  return read_planar_depth(seq, frame_info(seq, index, ctx), ctx);
}

}  // namespace mm::input
