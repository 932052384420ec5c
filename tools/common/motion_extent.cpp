#include "common/motion_extent.h"

#include <algorithm>
#include <cmath>

#include "mm/bitstream/fixed_point.h"

namespace mm::cli {
namespace {

// Where block b is displaced to (1/16 px) at t, as the decoder places it for
// mmdec_synthesize (spec.md 5.1.1-5.1.2; no per-frame projective params).
bool displacement_at(const bs::Face& f, const bs::Block& b, std::uint32_t width, std::uint32_t height,
                     std::uint32_t t, double& dx, double& dy) {
  if (f.motion_model == 0) {
    const std::uint32_t s = b.source == 0 ? t : bs::kTOne - t;
    dx = bs::trajectory_displacement(b.linear_x, b.has_quadratic ? b.quadratic_x : 0, s);
    dy = bs::trajectory_displacement(b.linear_y, b.has_quadratic ? b.quadratic_y : 0, s);
    return true;
  }
  const bs::ProjectiveParams zero;
  const bs::ProjectiveParams p =
      bs::blend_projective(f.endpoints[b.source][0], f.endpoints[b.source][1], zero, t, 0);
  const std::int64_t size = std::int64_t(1) << b.size_log2;
  const std::int64_t ax = (b.x + std::min<std::int64_t>(b.x + size, width)) * (bs::kOffsetOne / 2);
  const std::int64_t ay = (b.y + std::min<std::int64_t>(b.y + size, height)) * (bs::kOffsetOne / 2);
  std::int32_t ix = 0, iy = 0;
  if (!bs::projective_displacement(p, ax, ay, b.parallax, ix, iy)) return false;
  dx = ix;
  dy = iy;
  return true;
}

}  // namespace

bool MotionExtent::open(const std::uint8_t* data, std::size_t size, std::string& error) {
  return bs::scan_stream(data, size, map_, error);
}

const bs::Face* MotionExtent::face(std::uint32_t id) {
  if (const auto it = faces_.find(id); it != faces_.end()) return &it->second;
  if (id >= map_.faces.size() || !map_.faces[id].payload) return nullptr;
  bs::Face f;
  std::string error;
  if (!bs::read_face(map_.faces[id], map_.header, map_.header.node_count, f, error)) return nullptr;
  return &faces_.emplace(id, std::move(f)).first->second;
}

double MotionExtent::largest_path(std::uint32_t face_id, std::uint32_t ta, std::uint32_t tb, int steps) {
  const bs::Face* f = face(face_id);
  if (!f || ta == tb || f->source_count != 2) return 0;
  steps = std::max(1, steps);
  std::vector<std::uint32_t> ts(std::size_t(steps) + 1);
  for (int k = 0; k <= steps; ++k)
    ts[std::size_t(k)] = std::uint32_t(std::lround(ta + (double(tb) - double(ta)) * k / steps));
  double largest = 0;
  for (const bs::Block& b : f->blocks) {
    double path = 0, px = 0, py = 0;
    bool have = false;
    for (const std::uint32_t t : ts) {
      double x = 0, y = 0;
      if (!displacement_at(*f, b, map_.header.width, map_.header.height, t, x, y)) {
        have = false;  // behind the camera at this instant: the block's path is not drawn there
        continue;
      }
      if (have) path += std::hypot(x - px, y - py);
      px = x;
      py = y;
      have = true;
    }
    largest = std::max(largest, path);
  }
  return largest / bs::kOffsetOne;
}

}  // namespace mm::cli
