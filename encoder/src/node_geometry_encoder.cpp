#include "node_geometry_encoder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mm/core/planar_block.h"

namespace mm::enc {
namespace {

constexpr float kBehind = std::numeric_limits<float>::quiet_NaN();

double disparity_of(float depth) {
  return std::isfinite(depth) && depth > 0 ? 1.0 / double(depth) : 0.0;
}

struct Target {
  bs::ProjectiveParams params;
  std::vector<float> x, y;  // each pixel's exact position in the target (NaN: behind the camera)
};

class GeometryBuilder {
 public:
  GeometryBuilder(const SourceView& node, const std::vector<Camera>& cameras, const NodeGeometrySettings& s)
      : s_(s), w_(node.depth->width), h_(node.depth->height) {
    const std::size_t n = std::size_t(w_) * std::size_t(h_);
    disparity_.resize(n);
    absent_.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const float z = node.depth->values[i];
      absent_[i] = s.alpha && is_transparent(z);
      disparity_[i] = absent_[i] ? 0.0 : disparity_of(z);
    }
    for (const Camera& cam : cameras) {
      Target t;
      if (!planar_params(node.camera, cam, s.unit, t.params)) continue;
      const ProjectiveReal real = projective_between(node.camera, cam);
      t.x.resize(n);
      t.y.resize(n);
      for (int y = 0; y < h_; ++y)
        for (int x = 0; x < w_; ++x) {
          const std::size_t i = std::size_t(y) * std::size_t(w_) + std::size_t(x);
          const glm::dvec3 q = real.m * glm::dvec3(x + 0.5, y + 0.5, 1.0) + disparity_[i] * real.e;
          t.x[i] = q.z > 0 ? float(q.x / q.z) : kBehind;
          t.y[i] = q.z > 0 ? float(q.y / q.z) : kBehind;
        }
      targets_.push_back(std::move(t));
    }
    shift_ = precision_shift(node, cameras);
  }

  bs::NodeGeometry run(NodeGeometryStats& stats) {
    bs::NodeGeometry g;
    g.max_block_log2 = std::uint8_t(s_.max_block_log2);
    g.precision_shift = std::uint8_t(shift_);
    stats.precision_shift = shift_;
    const int root = 1 << s_.max_block_log2;
    for (int y = 0; y < h_; y += root)
      for (int x = 0; x < w_; x += root) {
        if (s_.rd_lambda > 0)
          rd_node(x, y, s_.max_block_log2, g);
        else
          node(x, y, s_.max_block_log2, g);
      }
    for (const bs::Block& b : g.blocks) {
      const Rect r = rect(b.x, b.y, b.size_log2);
      stats.pixels += std::size_t((r.x1 - r.x0) * (r.y1 - r.y0));
      if (b.size_log2 > 0) stats.max_error_px = std::max(stats.max_error_px, evaluate(b, r).worst);
    }
    stats.blocks = g.blocks.size();
    return g;
  }

 private:
  struct Rect {
    int x0, y0, x1, y1;
  };

  Rect rect(int x, int y, int log2) const {
    const int size = 1 << log2;
    return Rect{x, y, std::min(x + size, w_), std::min(y + size, h_)};
  }

  // By threshold: whole while every pixel lands within threshold_px.
  void node(int x, int y, int log2, bs::NodeGeometry& g) {
    if (x >= w_ || y >= h_) return;
    const Rect r = rect(x, y, log2);
    const int absent = count_absent(r);
    if (absent == (r.x1 - r.x0) * (r.y1 - r.y0)) return;  // nothing of the object here: an empty leaf
    if (absent == 0) {
      const bs::Block b = fit(r, log2);
      if (log2 == 0 || evaluate(b, r).worst <= s_.threshold_px) {
        g.blocks.push_back(b);
        return;
      }
    }
    const int half = 1 << (log2 - 1);
    node(x, y, log2 - 1, g);
    node(x + half, y, log2 - 1, g);
    node(x, y + half, log2 - 1, g);
    node(x + half, y + half, log2 - 1, g);
  }

  // By rate and distortion: whole unless its four children's error plus
  // their bits (at rd_lambda) cost less; never whole beyond rd_max_error_px.
  // Returns the cost of what it chose, with its blocks appended to g.
  double rd_node(int x, int y, int log2, bs::NodeGeometry& g) {
    if (x >= w_ || y >= h_) return 0;
    const Rect r = rect(x, y, log2);
    const int absent = count_absent(r);
    if (absent == (r.x1 - r.x0) * (r.y1 - r.y0)) return s_.rd_lambda * s_.rd_empty_bits;
    double keep = std::numeric_limits<double>::infinity();
    bs::Block b;
    if (absent == 0) {
      b = fit(r, log2);
      const Evaluation e = evaluate(b, r);
      if (log2 == 0 || e.worst <= s_.rd_max_error_px) keep = e.distortion + s_.rd_lambda * s_.rd_block_bits;
      if (log2 == 0) {
        g.blocks.push_back(b);
        return keep;
      }
    }
    const std::size_t mark = g.blocks.size();
    const int half = 1 << (log2 - 1);
    double split = s_.rd_lambda;  // the split flag
    split += rd_node(x, y, log2 - 1, g) + rd_node(x + half, y, log2 - 1, g);
    split += rd_node(x, y + half, log2 - 1, g) + rd_node(x + half, y + half, log2 - 1, g);
    if (keep <= split) {
      g.blocks.resize(mark);
      g.blocks.push_back(b);
      return keep;
    }
    return split;
  }

  // How far one disparity step moves a pixel at most (sampled on a grid, at
  // its own depth, in every target): the shift keeps a step under
  // disparity_step_px.
  int precision_shift(const SourceView& node, const std::vector<Camera>& cameras) const {
    double most = 0;
    for (const Camera& cam : cameras) {
      const ProjectiveReal real = projective_between(node.camera, cam);
      for (int y = 4; y < h_; y += 8)
        for (int x = 4; x < w_; x += 8) {
          const double d = disparity_[index(x, y)];
          glm::dvec2 a, b;
          if (!projective_displacement_real(real, x + 0.5, y + 0.5, d, a) ||
              !projective_displacement_real(real, x + 0.5, y + 0.5, d + s_.unit, b))
            continue;
          most = std::max(most, glm::length(b - a));
        }
    }
    if (!(most > 0)) return 0;
    const int shift = int(std::floor(std::log2(s_.disparity_step_px / most)));
    return std::clamp(shift, 0, 12);
  }

  static std::int64_t round_to_step(double v, int shift) {
    const double step = std::ldexp(1.0, shift);
    return std::int64_t(std::round(v / step) * step);
  }

  int count_absent(const Rect& r) const {
    if (!s_.alpha) return 0;
    int n = 0;
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) n += absent_[index(x, y)];
    return n;
  }

  std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(w_) + std::size_t(x); }

  // The least-squares plane of the block's disparities about its anchor
  // (its centre: the x and y terms are then independent), quantised.
  bs::Block fit(const Rect& r, int log2) const {
    const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
    double sum = 0, sxd = 0, syd = 0, sxx = 0, syy = 0;
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) {
        const double d = disparity_[index(x, y)], u = x + 0.5 - cx, v = y + 0.5 - cy;
        sum += d;
        sxd += u * d;
        syd += v * d;
        sxx += u * u;
        syy += v * v;
      }
    const double n = double((r.x1 - r.x0) * (r.y1 - r.y0));
    bs::Block b;
    b.x = std::uint16_t(r.x0);
    b.y = std::uint16_t(r.y0);
    b.size_log2 = std::uint8_t(log2);
    // To the precision the stream will code it with (the coded plane lies
    // within half a step of the fit, as this does).
    const std::int64_t level = round_to_step(sum / n / s_.unit, shift_);
    b.disparity = b.parallax = std::uint16_t(std::clamp<std::int64_t>(level, 0, bs::kMaxDisparity));
    if (log2 >= bs::kGradientMinLog2) {
      const double scale = std::ldexp(1.0, bs::kGradientFracBits) / s_.unit;
      const std::int64_t lim = bs::kMaxGradient;
      const int gs = bs::gradient_shift(shift_, log2);
      b.gradient_x =
          std::int32_t(std::clamp(round_to_step(sxx > 0 ? sxd / sxx * scale : 0.0, gs), -lim, lim));
      b.gradient_y =
          std::int32_t(std::clamp(round_to_step(syy > 0 ? syd / syy * scale : 0.0, gs), -lim, lim));
    }
    return b;
  }

  struct Evaluation {
    double worst = 0;       // px
    double distortion = 0;  // with rd: squared error the misplacement causes, per target
  };

  // How far the decoder's affine map puts the block's pixels from where
  // their own depth puts them, over all targets: the largest distance and
  // (weighted by what a misplaced pixel changes there) the squared error.
  Evaluation evaluate(const bs::Block& b, const Rect& r) const {
    Evaluation e;
    double& worst = e.worst;
    for (const Target& t : targets_) {
      core::PlanarWarp w;
      const bool drawn = core::planar_warp(b, w_, h_, t.params, w);
      const double kx = 1.0 / (2.0 * double(w.half_x)), ky = 1.0 / (2.0 * double(w.half_y));
      for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
          const std::size_t i = index(x, y);
          if (std::isnan(t.x[i])) continue;  // behind this camera: never shown there
          if (!drawn) {
            e.worst = e.distortion = std::numeric_limits<double>::infinity();
            return e;
          }
          const double du = (16.0 * x + 8 - double(w.anchor_x)) * kx,
                       dv = (16.0 * y + 8 - double(w.anchor_y)) * ky;
          const double px = (double(w.p0x) + double(w.span_xx) * du + double(w.span_yx) * dv) / 16.0;
          const double py = (double(w.p0y) + double(w.span_xy) * du + double(w.span_yy) * dv) / 16.0;
          const double ex = px - double(t.x[i]), ey = py - double(t.y[i]), e2 = ex * ex + ey * ey;
          worst = std::max(worst, std::sqrt(e2));
          if (s_.weight) e.distortion += double((*s_.weight)[i]) * e2;
        }
    }
    if (!targets_.empty()) e.distortion /= double(targets_.size());
    return e;
  }

  const NodeGeometrySettings& s_;
  int w_, h_;
  std::vector<double> disparity_;
  std::vector<std::uint8_t> absent_;
  std::vector<Target> targets_;
  int shift_ = 0;
};

}  // namespace

bs::NodeGeometry encode_node_geometry(const SourceView& node, const std::vector<Camera>& targets,
                                      const NodeGeometrySettings& settings, NodeGeometryStats& stats) {
  stats = NodeGeometryStats{};
  return GeometryBuilder(node, targets, settings).run(stats);
}

double geometry_unit(const std::vector<const DepthImage*>& depths) {
  std::vector<double> sample;
  for (const DepthImage* d : depths)
    for (std::size_t i = 0; i < d->values.size(); i += 7) {
      const float z = d->values[i];
      if (!is_transparent(z)) sample.push_back(disparity_of(z));
    }
  return parallax_unit(std::move(sample));
}

bool planar_params(const Camera& source, const Camera& target, double unit, bs::ProjectiveParams& out) {
  return quantise_projective(projective_between(source, target), unit, out);
}

}  // namespace mm::enc
