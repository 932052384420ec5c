#include "camera_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "mm/bitstream/byte_io.h"
#include "mm/bitstream/syntax.h"

namespace mm::dec {
namespace {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<std::array<double, 3>, 3>;  // [row][column]

Vec3 sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 add_scaled(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}

Mat3 mul(const Mat3& a, const Mat3& b) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}
Vec3 mul(const Mat3& a, const Vec3& v) {
  return {dot(a[0], v), dot(a[1], v), dot(a[2], v)};
}
Mat3 transpose(const Mat3& a) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = a[j][i];
  return r;
}

Mat3 rotation(const ViewCamera& c) {
  Mat3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[i][j] = c.cam_to_world[std::size_t(4 * i + j)];
  return r;
}
Vec3 centre(const ViewCamera& c) {
  return {c.cam_to_world[3], c.cam_to_world[7], c.cam_to_world[11]};
}

// Pixel (u, v, 1) times planar depth from a camera-space point (OpenGL axes:
// u = cx + fx x / -z, v = cy - fy y / -z), and its inverse.
Mat3 pixel_from_camera(const ViewCamera& c) {
  return {{{c.fx, 0, -c.cx}, {0, -c.fy, -c.cy}, {0, 0, -1}}};
}
Mat3 camera_from_pixel(const ViewCamera& c) {
  return {{{1 / c.fx, 0, -c.cx / c.fx}, {0, -1 / c.fy, c.cy / c.fy}, {0, 0, -1}}};
}

// spec.md 11.6: M = K_v R_v^T R_s K_s^-1 and e = K_v R_v^T (c_s - c_v).
void projective_between(const ViewCamera& source, const ViewCamera& view, Mat3& m, Vec3& e) {
  const Mat3 kv_rvt = mul(pixel_from_camera(view), transpose(rotation(view)));
  m = mul(mul(kv_rvt, rotation(source)), camera_from_pixel(source));
  e = mul(kv_rvt, sub(centre(source), centre(view)));
}

// The params' fixed point: m in 2^-28, e in 2^-28 per disparity unit per
// 1/16 px (11.6); false past 3.6.1's bounds.
bool quantise(const Mat3& m, const Vec3& e, double unit, bs::ProjectiveParams& out) {
  const double scale = std::ldexp(1.0, bs::kProjectiveFracBits);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const double v = std::round(m[std::size_t(r)][std::size_t(c)] * scale);
      const double limit = double(c == 2 ? bs::kMaxProjectiveShift : bs::kMaxProjectiveLinear);
      if (!(std::abs(v) <= limit)) return false;
      out.m[3 * r + c] = std::int64_t(v);
    }
    const double v = std::round(e[std::size_t(r)] * unit * scale * bs::kOffsetOne);
    if (!(std::abs(v) <= double(bs::kMaxProjectiveEpipole))) return false;
    out.e[r] = std::int64_t(v);
  }
  return true;
}

// The disparity unit of a face's params, read back from its endpoints: each
// coded epipole is the geometric one times unit * 2^28 * 16. 0 when no two
// of its nodes are apart.
double face_unit(const FaceCameras& f) {
  double num = 0, den = 0;
  for (int s = 0; s < f.source_count; ++s)
    for (int j = 0; j < f.source_count; ++j) {
      if (s == j) continue;
      Mat3 m;
      Vec3 e;
      projective_between(f.nodes[std::size_t(s)], f.nodes[std::size_t(j)], m, e);
      const bs::ParamCoefficients& coded = f.endpoints.endpoints[s][j];
      for (int r = 0; r < 3; ++r) {
        num += double(coded[std::size_t(9 + r)]) * e[std::size_t(r)];
        den += e[std::size_t(r)] * e[std::size_t(r)];
      }
    }
  const double fixed = std::ldexp(1.0, bs::kProjectiveFracBits) * bs::kOffsetOne;
  return den > 0 ? num / (den * fixed) : 0;
}

// The point of segment a-b nearest p, as the weight of b.
double segment_weight(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const double len2 = dot(ab, ab);
  return len2 > 0 ? std::clamp(dot(sub(p, a), ab) / len2, 0.0, 1.0) : 0.0;
}

struct Weights {
  double w1 = 0, w2 = 0, distance = 0;
};

Weights nearest_on_face(const FaceCameras& f, const Vec3& p) {
  const Vec3 c0 = centre(f.nodes[0]), c1 = centre(f.nodes[1]);
  const auto point = [&](double w1, double w2) {
    Vec3 q = add_scaled(c0, sub(c1, c0), w1);
    if (f.source_count == 3) q = add_scaled(q, sub(centre(f.nodes[2]), c0), w2);
    const Vec3 d = sub(p, q);
    return Weights{w1, w2, std::sqrt(dot(d, d))};
  };
  if (f.source_count == 2) return point(segment_weight(p, c0, c1), 0);
  // A triangle: the plane's nearest point if it lies inside, else the
  // nearest point of its edges.
  const Vec3 c2 = centre(f.nodes[2]), a = sub(c1, c0), b = sub(c2, c0), d = sub(p, c0);
  const double aa = dot(a, a), ab = dot(a, b), bb = dot(b, b), det = aa * bb - ab * ab;
  if (det > 1e-18 * aa * bb) {
    const double w1 = (bb * dot(d, a) - ab * dot(d, b)) / det, w2 = (aa * dot(d, b) - ab * dot(d, a)) / det;
    if (w1 >= 0 && w2 >= 0 && w1 + w2 <= 1) return point(w1, w2);
  }
  Weights best = point(segment_weight(p, c0, c1), 0);
  const Weights on02 = point(0, segment_weight(p, c0, c2));
  if (on02.distance < best.distance) best = on02;
  const double w = segment_weight(p, c1, c2);
  const Weights on12 = point(1 - w, w);
  if (on12.distance < best.distance) best = on12;
  return best;
}

}  // namespace

bool valid_camera(const ViewCamera& c, std::string& error) {
  for (double v : c.cam_to_world)
    if (!std::isfinite(v)) return error = "the camera's pose is not finite", false;
  if (!(std::isfinite(c.fx) && std::isfinite(c.fy) && std::isfinite(c.cx) && std::isfinite(c.cy)) ||
      !(c.fx > 0) || !(c.fy > 0))
    return error = "the camera's intrinsics are not finite with positive focal lengths", false;
  const Mat3 r = rotation(c), rtr = mul(transpose(r), r);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(rtr[std::size_t(i)][std::size_t(j)] - (i == j ? 1.0 : 0.0)) > 1e-6)
        return error = "the camera's pose is not a rotation and a translation", false;
  const double det = dot(r[0], {r[1][1] * r[2][2] - r[1][2] * r[2][1], r[1][2] * r[2][0] - r[1][0] * r[2][2],
                                r[1][0] * r[2][1] - r[1][1] * r[2][0]});
  if (det < 0) return error = "the camera's pose is mirrored", false;
  return true;
}

bool same_camera(const ViewCamera& a, const ViewCamera& b) {
  const auto near = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max({1.0, std::abs(x), std::abs(y)});
  };
  if (!near(a.fx, b.fx) || !near(a.fy, b.fy) || !near(a.cx, b.cx) || !near(a.cy, b.cy)) return false;
  for (std::size_t i = 0; i < a.cam_to_world.size(); ++i)
    if (!near(a.cam_to_world[i], b.cam_to_world[i])) return false;
  return true;
}

bool place_camera(const ViewCamera& camera, const std::vector<FaceCameras>& faces, CameraPlacement& out,
                  std::string& error) {
  if (!valid_camera(camera, error)) return false;
  if (faces.empty()) return error = "the stream has no face to view a camera from", false;
  const Vec3 p = centre(camera);
  const FaceCameras* best = nullptr;
  Weights where;
  for (const FaceCameras& f : faces) {
    const Weights w = nearest_on_face(f, p);
    if (!best || w.distance < where.distance) best = &f, where = w;
  }
  out = CameraPlacement{};
  out.face_id = best->face_id;
  out.distance = where.distance;
  out.t = std::uint32_t(std::lround(std::clamp(where.w1, 0.0, 1.0) * bs::kTOne));
  out.t2 = std::uint32_t(std::lround(std::clamp(where.w2, 0.0, 1.0) * bs::kTOne));
  if (out.t + out.t2 > bs::kTOne) out.t2 = bs::kTOne - out.t;
  if (!bs::uses_projective_params(best->motion_model) || !best->endpoints.usable) return true;
  // The unit of this face, or of any face of the stream where this one's
  // nodes do not move apart (one unit serves a whole planar sequence).
  double unit = face_unit(*best);
  for (std::size_t i = 0; unit <= 0 && i < faces.size(); ++i)
    if (bs::uses_projective_params(faces[i].motion_model) && faces[i].endpoints.usable)
      unit = face_unit(faces[i]);
  if (!(unit > 0)) unit = 1;  // no node moves: parallax moves nothing either
  for (int s = 0; s < best->source_count; ++s) {
    Mat3 m;
    Vec3 e;
    projective_between(best->nodes[std::size_t(s)], camera, m, e);
    if (!quantise(m, e, unit, out.params.emplace_back()))
      return error = "the camera is too far from face " + std::to_string(best->face_id) +
                     "'s nodes for projective params (spec.md 3.6.1)",
             false;
  }
  return true;
}

std::optional<ViewCamera> node_camera(const bs::ChunkRef& node) {
  bs::ByteReader r(node.payload, node.size);
  r.u32();  // node_id
  r.u32();  // frame_index
  ViewCamera c;
  c.fx = r.f64();
  c.fy = r.f64();
  c.cx = r.f64();
  c.cy = r.f64();
  for (double& v : c.cam_to_world) v = r.f64();
  if (!r.ok()) return std::nullopt;
  std::string why;
  if (!valid_camera(c, why)) return std::nullopt;
  return c;
}

std::optional<FaceCameras> face_cameras(const bs::ChunkRef& face,
                                        const std::function<std::optional<ViewCamera>(std::uint32_t)>& node) {
  bs::ByteReader r(face.payload, face.size);
  FaceCameras f;
  f.face_id = r.u32();
  f.source_count = int(r.u8());
  if (!r.ok() || f.source_count < 2 || f.source_count > 3) return std::nullopt;
  for (int s = 0; s < f.source_count; ++s) {
    f.node_ids[std::size_t(s)] = r.u32();
    const std::optional<ViewCamera> c = node(f.node_ids[std::size_t(s)]);
    if (!r.ok() || !c) return std::nullopt;
    f.nodes[std::size_t(s)] = *c;
  }
  f.motion_model = std::uint8_t(r.u8());
  if (!r.ok()) return std::nullopt;
  f.endpoints = bs::face_param_state(face.payload, face.size);
  return f;
}

}  // namespace mm::dec
