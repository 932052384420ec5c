#include "mm/core/canvas.h"

#include "mm/core/merge_two.h"

namespace mm::core {

void Canvas::reset(int width, int height, int sources) {
  size(width, height, sources);
  clear_rows(0, height);
}

void Canvas::size(int width, int height, int sources) {
  width_ = width;
  height_ = height;
  sources_ = sources;
  const std::size_t n = std::size_t(width) * std::size_t(height);
  // resize() keeps capacity, so steady-state decoding does not allocate;
  // only coverage needs clearing, colours and labels are written before use.
  for (int s = 0; s < sources; ++s) {
    Layer& l = layers_[s];
    l.rgb.resize(n * 3);
    l.label.resize(n);
    l.covered.resize(n);
  }
  coverage_.resize(n);
  labels_.resize(n);
}

void Canvas::clear_rows(int y0, int y1) {
  const std::size_t w = std::size_t(width_);
  for (int s = 0; s < sources_; ++s)
    std::memset(layers_[s].covered.data() + std::size_t(y0) * w, 0, std::size_t(y1 - y0) * w);
}

std::size_t Canvas::resolve(const std::uint32_t* weights, RgbImage& out) {
  prepare_output(out);
  return resolve_rows(weights, out, 0, height_);
}

void Canvas::prepare_output(RgbImage& out) const {
  if (out.width != width_ || out.height != height_) out = RgbImage(width_, height_);
}

std::size_t Canvas::resolve_rows(const std::uint32_t* weights, RgbImage& out, int y0, int y1) {
  // Every pixel is merged on its own, so any split into rows gives the same
  // bytes.
  const std::size_t first = std::size_t(y0) * std::size_t(width_);
  const std::size_t n = std::size_t(y1 - y0) * std::size_t(width_);
  if (sources_ == 2 && weights[0] + weights[1] == 256) {
    const LayerView a{layers_[0].rgb.data() + 3 * first, layers_[0].label.data() + first,
                      layers_[0].covered.data() + first};
    const LayerView b{layers_[1].rgb.data() + 3 * first, layers_[1].label.data() + first,
                      layers_[1].covered.data() + first};
    static const MergeTwoFn merge_two = merge_two_for_cpu();
    return merge_two(a, b, weights[0], weights[1], n, out.pixels.data() + 3 * first, coverage_.data() + first,
                     labels_.data() + first);
  }
  LayerView view[kMaxSources];
  std::uint32_t w[kMaxSources];
  for (int s = 0; s < sources_; ++s) {
    view[s] = {layers_[s].rgb.data() + 3 * first, layers_[s].label.data() + first,
               layers_[s].covered.data() + first};
    w[s] = weights[s];
  }
  const int sources = sources_;
  std::uint8_t* const dst = out.pixels.data() + 3 * first;
  std::uint8_t* const coverage = coverage_.data() + first;
  std::uint16_t* const labels = labels_.data() + first;
  std::size_t uncovered = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // The nearest surface any layer shows here; ties go to the lower source.
    int nearest = -1;
    std::uint16_t label = 0;
    for (int s = 0; s < sources; ++s)
      if (view[s].covered[i] && (nearest < 0 || view[s].label[i] > label)) {
        nearest = s;
        label = view[s].label[i];
      }
    std::uint8_t* px = dst + i * 3;
    coverage[i] = nearest >= 0;
    labels[i] = label;
    if (nearest < 0) {
      px[0] = px[1] = px[2] = 0;
      ++uncovered;
      continue;
    }
    std::uint32_t sum0 = 0, sum1 = 0, sum2 = 0, total = 0;
    int participants = 0;
    for (int s = 0; s < sources; ++s) {
      if (!view[s].covered[i] || !same_surface(view[s].label[i], label)) continue;
      const std::uint8_t* c = view[s].rgb + i * 3;
      sum0 += w[s] * c[0];
      sum1 += w[s] * c[1];
      sum2 += w[s] * c[2];
      total += w[s];
      ++participants;
    }
    if (participants == 1) {
      const std::uint8_t* c = view[nearest].rgb + i * 3;
      px[0] = c[0];
      px[1] = c[1];
      px[2] = c[2];
    } else if (total == 256) {  // all sources of a face: the weights sum to one
      px[0] = std::uint8_t((sum0 + 128) >> 8);
      px[1] = std::uint8_t((sum1 + 128) >> 8);
      px[2] = std::uint8_t((sum2 + 128) >> 8);
    } else {
      px[0] = std::uint8_t((sum0 + total / 2) / total);
      px[1] = std::uint8_t((sum1 + total / 2) / total);
      px[2] = std::uint8_t((sum2 + total / 2) / total);
    }
  }
  return uncovered;
}

}  // namespace mm::core
