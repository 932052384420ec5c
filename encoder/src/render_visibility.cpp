// unseen_pixels (render_planner.h): which pixels of a target view no source
// sees, either exactly from the target's own depth or, without it, by
// forward-splatting the sources' depth into the target.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mm/encoder/render_planner.h"

namespace mm::enc {
namespace {

// One evaluated pixel per step x step block: the block's centre pixel. The
// last block of a row or column may be narrower.
struct SampleGrid {
  int width = 0, height = 0, step = 1, cols = 0, rows = 0;
  SampleGrid(int w, int h, int s)
      : width(w), height(h), step(s), cols((w + s - 1) / s), rows((h + s - 1) / s) {}
  int sample_x(int i) const { return i * step + std::min(step, width - i * step) / 2; }
  int sample_y(int j) const { return j * step + std::min(step, height - j * step) / 2; }
  // Gives every pixel of each block its sample's value.
  void fill(const std::vector<std::uint8_t>& samples, std::vector<std::uint8_t>& out) const {
    out.assign(std::size_t(width) * std::size_t(height), 0);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        out[std::size_t(y) * std::size_t(width) + std::size_t(x)] =
            samples[std::size_t(y / step) * std::size_t(cols) + std::size_t(x / step)];
  }
};

bool inside(const DepthImage& d, double u, double v) {
  return u >= 0 && v >= 0 && u < d.width && v < d.height;
}

float depth_at(const DepthImage& d, int x, int y) {
  return d.at(std::clamp(x, 0, d.width - 1), std::clamp(y, 0, d.height - 1));
}

// The top-left of the 2x2 pixels whose centres surround image position (u, v).
struct Footprint {
  int x0 = 0, y0 = 0;
};

Footprint footprint(double u, double v) {
  return {int(std::floor(u - 0.5)), int(std::floor(v - 0.5))};
}

// 1 / depth of source pixel (x, y): 0 for sky, NaN for no surface or outside
// the image.
double disparity(const DepthImage& d, int x, int y) {
  if (x < 0 || y < 0 || x >= d.width || y >= d.height) return std::numeric_limits<double>::quiet_NaN();
  const double z = d.at(x, y);
  return z > 0 ? 1.0 / z : std::numeric_limits<double>::quiet_NaN();
}

// The disparity slope per pixel at (x, y) along (sx, sy), from one side: the
// side whose next difference agrees best with it, i.e. the side on the
// pixel's own plane (disparity is affine in the image on a plane), so that a
// crease or an edge next to the pixel does not bend it. 0 without neighbours.
double slope(const DepthImage& d, int x, int y, int sx, int sy, double d0) {
  const double inf = std::numeric_limits<double>::infinity();
  const double n1 = disparity(d, x + sx, y + sy), n2 = disparity(d, x + 2 * sx, y + 2 * sy);
  const double p1 = disparity(d, x - sx, y - sy), p2 = disparity(d, x - 2 * sx, y - 2 * sy);
  const double forward = n1 - d0, backward = d0 - p1;
  // Unavailable: inf; one difference only: a finite penalty above any real disagreement.
  const auto disagreement = [&](double first, double second) {
    return std::isnan(first) ? inf : std::isnan(second) ? 1e300 : std::abs(first - second);
  };
  const double ef = disagreement(forward, n2 - n1), eb = disagreement(backward, p1 - p2);
  if (std::isinf(ef) && std::isinf(eb)) return 0;
  if (ef == eb) return std::abs(forward) <= std::abs(backward) ? forward : backward;
  return ef < eb ? forward : backward;
}

struct Source {
  const DepthImage* depth = nullptr;
  Intrinsics k;
  glm::dmat4 world_to_cam{1.0};
};

// Whether the source sees world point p: one of the 2x2 source pixels around
// its landing position, continued along its own plane to that position, has
// the point's disparity within the tolerance (see unseen_pixels).
bool sees_point(const Source& s, const glm::dvec3& p, double tolerance) {
  const Projection pr = project(s.k, s.world_to_cam, p);
  if (!(pr.z > 0) || !inside(*s.depth, pr.u, pr.v)) return false;
  const Footprint f = footprint(pr.u, pr.v);
  for (int j = 0; j < 4; ++j) {
    const int x = f.x0 + (j & 1), y = f.y0 + (j >> 1);
    const double d0 = disparity(*s.depth, x, y);
    if (!(d0 > 0)) continue;  // sky, no surface, outside
    if (std::abs(d0 * pr.z - 1.0) <= tolerance) return true;
    const double predicted = d0 + slope(*s.depth, x, y, 1, 0, d0) * (pr.u - (x + 0.5)) +
                             slope(*s.depth, x, y, 0, 1, d0) * (pr.v - (y + 0.5));
    if (std::abs(predicted * pr.z - 1.0) <= tolerance) return true;
  }
  return false;
}

// Whether the source sees the sky in world direction `dir`.
bool sees_sky(const Source& s, const glm::dvec3& dir) {
  const glm::dvec4 q = s.world_to_cam * glm::dvec4(dir, 0.0);
  const double z = -q.z;
  if (!(z > 0)) return false;
  const double u = s.k.cx + s.k.fx * q.x / z, v = s.k.cy - s.k.fy * q.y / z;
  if (!inside(*s.depth, u, v)) return false;
  const Footprint f = footprint(u, v);
  for (int j = 0; j < 4; ++j)
    if (std::isinf(depth_at(*s.depth, f.x0 + (j & 1), f.y0 + (j >> 1)))) return true;
  return false;
}

std::vector<Source> sources_of(const std::vector<DepthView>& views) {
  std::vector<Source> out;
  for (const DepthView& v : views) out.push_back({v.depth, v.camera.k, glm::inverse(v.camera.cam_to_world)});
  return out;
}

// Exact: 1 per sample that no source sees.
std::vector<std::uint8_t> unseen_exact(const DepthImage& depth, const Camera& target, const SampleGrid& grid,
                                       const std::vector<DepthView>& views, double tolerance) {
  const std::vector<Source> sources = sources_of(views);
  std::vector<std::uint8_t> out(std::size_t(grid.cols) * std::size_t(grid.rows), 0);
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.cols; ++i) {
      const int x = grid.sample_x(i), y = grid.sample_y(j);
      const double z = depth.at(x, y), u = x + 0.5, v = y + 0.5;
      if (!(z > 0)) continue;  // no surface (transparent, NaN): nothing to render
      bool seen = false;
      if (std::isinf(z)) {
        const glm::dvec3 dir = ray_direction(target, u, v);
        for (std::size_t s = 0; s < sources.size() && !seen; ++s) seen = sees_sky(sources[s], dir);
      } else {
        const glm::dvec3 p = unproject(target, u, v, z);
        for (std::size_t s = 0; s < sources.size() && !seen; ++s) seen = sees_point(sources[s], p, tolerance);
      }
      out[std::size_t(j) * std::size_t(grid.cols) + std::size_t(i)] = seen ? 0 : 1;
    }
  }
  return out;
}

struct Point2 {
  double u = 0, v = 0;
};

// Marks the target samples covered by triangles (the forward splat).
class Coverage {
 public:
  explicit Coverage(const SampleGrid& grid)
      : grid_(grid), covered_(std::size_t(grid.cols) * std::size_t(grid.rows), 0) {}

  void triangle(const Point2& a, const Point2& b, const Point2& c) {
    const double area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
    if (!(std::abs(area) > 1e-12)) return;  // degenerate (or NaN)
    const double umin = std::max(0.0, std::min({a.u, b.u, c.u})),
                 umax = std::min(double(grid_.width), std::max({a.u, b.u, c.u}));
    const double vmin = std::max(0.0, std::min({a.v, b.v, c.v})),
                 vmax = std::min(double(grid_.height), std::max({a.v, b.v, c.v}));
    if (!(umin <= umax && vmin <= vmax)) return;
    // Inclusive edges with a little slack: double coverage is harmless, a
    // crack between neighbouring triangles is not.
    const double sign = area > 0 ? 1.0 : -1.0, slack = -1e-9 * std::abs(area);
    const auto edge = [&](const Point2& p, const Point2& q, double u, double v) {
      return sign * ((q.u - p.u) * (v - p.v) - (q.v - p.v) * (u - p.u));
    };
    const int i0 = index_of(umin, grid_.cols), i1 = index_of(umax, grid_.cols);
    const int j0 = index_of(vmin, grid_.rows), j1 = index_of(vmax, grid_.rows);
    for (int j = j0; j <= j1; ++j) {
      const double v = grid_.sample_y(j) + 0.5;
      if (v < vmin || v > vmax) continue;
      for (int i = i0; i <= i1; ++i) {
        const double u = grid_.sample_x(i) + 0.5;
        if (u < umin || u > umax) continue;
        if (edge(a, b, u, v) >= slack && edge(b, c, u, v) >= slack && edge(c, a, u, v) >= slack)
          covered_[std::size_t(j) * std::size_t(grid_.cols) + std::size_t(i)] = 1;
      }
    }
  }
  const std::vector<std::uint8_t>& covered() const { return covered_; }

 private:
  // The block whose sample may sit at continuous coordinate t (a sample of
  // block i lies in [i * step + 0.5, (i + 1) * step)).
  int index_of(double t, int count) const {
    return std::clamp(int(std::floor((t - 0.5) / grid_.step)), 0, count - 1);
  }

  SampleGrid grid_;
  std::vector<std::uint8_t> covered_;
};

// A source's cells (step x step pixels, depth at the centre pixel) as seen
// from the target. Target camera coordinates of the source point at planar
// depth z on the ray through source position (u, v) are origin + z * ray(u, v).
class SourceMesh {
 public:
  SourceMesh(const DepthView& view, const Camera& target, int step)
      : grid_(view.depth->width, view.depth->height, step), k_(target.k) {
    const glm::dmat4 m = glm::inverse(target.cam_to_world) * view.camera.cam_to_world;
    const glm::dmat3 r(m);
    origin_ = glm::dvec3(m[3]);
    const Intrinsics& ks = view.camera.k;
    for (int j = 0; j <= grid_.rows; ++j) {
      const double v = std::min(j * step, grid_.height);
      for (int i = 0; i <= grid_.cols; ++i) {
        const double u = std::min(i * step, grid_.width);
        ray_.push_back(r * glm::dvec3((u - ks.cx) / ks.fx, -(v - ks.cy) / ks.fy, -1.0));
      }
    }
    for (int j = 0; j < grid_.rows; ++j)
      for (int i = 0; i < grid_.cols; ++i) {
        const float z = view.depth->at(grid_.sample_x(i), grid_.sample_y(j));
        depth_.push_back(z);
        disparity_.push_back(z > 0 ? 1.0 / z : std::numeric_limits<double>::quiet_NaN());
      }
  }

  // Each cell as two triangles between its corners.
  void splat(Coverage& coverage) const {
    for (int j = 0; j < grid_.rows; ++j) {
      for (int i = 0; i < grid_.cols; ++i) {
        Point2 c[4];
        if (!corner(i, j, i, j, c[0]) || !corner(i + 1, j, i, j, c[1]) || !corner(i + 1, j + 1, i, j, c[2]) ||
            !corner(i, j + 1, i, j, c[3]))
          continue;
        coverage.triangle(c[0], c[1], c[2]);
        coverage.triangle(c[0], c[2], c[3]);
      }
    }
  }

 private:
  const glm::dvec3& ray(int ni, int nj) const {
    return ray_[std::size_t(nj) * std::size_t(grid_.cols + 1) + std::size_t(ni)];
  }

  // Where the point at depth z on `ray` lands in the target; false for no
  // surface (transparent) or a point behind the target camera.
  bool land(const glm::dvec3& r, float z, Point2& out) const {
    if (!(z > 0)) return false;
    const glm::dvec3 q = std::isinf(z) ? r : origin_ + double(z) * r;
    const double depth = -q.z;
    if (!(depth > 1e-9 * glm::length(q))) return false;
    out = {k_.cx + k_.fx * q.x / depth, k_.cy - k_.fy * q.y / depth};
    return true;
  }

  std::size_t index(int i, int j) const { return std::size_t(j) * std::size_t(grid_.cols) + std::size_t(i); }
  double disparity_of(int i, int j) const {
    if (i < 0 || j < 0 || i >= grid_.cols || j >= grid_.rows) return std::numeric_limits<double>::quiet_NaN();
    return disparity_[index(i, j)];
  }

  // Whether neighbouring cells p and q = p + (di, dj) are one surface: the
  // disparity step between them is small, or at most twice a step next to it
  // on the line through them (a plane steps evenly, a crease changes its step
  // gradually; an occluding edge is an isolated step).
  bool continuous(int pi, int pj, int di, int dj) const {
    const double dp = disparity_of(pi, pj), dq = disparity_of(pi + di, pj + dj);
    const double step = std::abs(dq - dp);
    if (!(step <= kSmallStep * std::max(dp, dq))) {
      const double before = std::abs(dp - disparity_of(pi - di, pj - dj));
      const double after = std::abs(disparity_of(pi + 2 * di, pj + 2 * dj) - dq);
      const double neighbour = std::max(std::isnan(before) ? 0.0 : before, std::isnan(after) ? 0.0 : after);
      return step <= 2 * neighbour;
    }
    return true;
  }

  // Corner node (ni, nj) of cell (pi, pj): the mean landing, at the node, of
  // the cells around it on the cell's surface: continuous with it, or landing
  // within 1 px of its own landing there (too close for a gap to matter).
  bool corner(int ni, int nj, int pi, int pj, Point2& out) const {
    const glm::dvec3& r = ray(ni, nj);
    Point2 own;
    if (!land(r, depth_[index(pi, pj)], own)) return false;
    Point2 sum;
    int n = 0;
    for (int cj = std::max(nj - 1, 0); cj <= std::min(nj, grid_.rows - 1); ++cj) {
      for (int ci = std::max(ni - 1, 0); ci <= std::min(ni, grid_.cols - 1); ++ci) {
        Point2 p;
        if (!land(r, depth_[index(ci, cj)], p)) continue;
        const double du = p.u - own.u, dv = p.v - own.v;
        if (du * du + dv * dv > 1.0 && !continuous(pi, pj, ci - pi, cj - pj)) continue;
        sum.u += p.u;
        sum.v += p.v;
        ++n;
      }
    }
    out = {sum.u / n, sum.v / n};  // n >= 1: the cell itself
    return true;
  }

  // A disparity step this small (relative) always joins two cells.
  static constexpr double kSmallStep = 0.01;

  SampleGrid grid_;
  Intrinsics k_;
  glm::dvec3 origin_{0.0};
  std::vector<glm::dvec3> ray_;    // per node, (cols + 1) x (rows + 1)
  std::vector<float> depth_;       // per cell
  std::vector<double> disparity_;  // per cell: 1 / depth, 0 for sky, NaN for no surface
};

void check_inputs(const DepthImage* target_depth, int width, int height,
                  const std::vector<DepthView>& sources, const VisibilityOptions& options) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("unseen_pixels: " + what); };
  if (width < 1 || height < 1) fail("the target size must be positive");
  if (options.sample_step < 1) fail("sample_step must be at least 1");
  if (!(options.depth_tolerance >= 0)) fail("depth_tolerance must not be negative");
  if (target_depth && (target_depth->width != width || target_depth->height != height))
    fail("the target depth is not " + std::to_string(width) + "x" + std::to_string(height));
  for (const DepthView& s : sources)
    if (!s.depth || s.depth->width < 1 || s.depth->height < 1 ||
        s.depth->values.size() != std::size_t(s.depth->width) * std::size_t(s.depth->height))
      fail("a source has no depth");
}

}  // namespace

void unseen_pixels(const DepthImage* target_depth, const Camera& target, int width, int height,
                   const std::vector<DepthView>& sources, const VisibilityOptions& options,
                   std::vector<std::uint8_t>& unseen) {
  check_inputs(target_depth, width, height, sources, options);
  const SampleGrid grid(width, height, options.sample_step);
  std::vector<std::uint8_t> samples;
  if (target_depth) {
    samples = unseen_exact(*target_depth, target, grid, sources, options.depth_tolerance);
  } else {
    Coverage coverage(grid);
    for (const DepthView& s : sources) SourceMesh(s, target, options.sample_step).splat(coverage);
    samples = coverage.covered();
    for (std::uint8_t& s : samples) s = s ? 0 : 1;
  }
  grid.fill(samples, unseen);
}

}  // namespace mm::enc
