#include "planar_sequence.h"

#include <algorithm>

#include "frame_param_coder.h"
#include "node_geometry_encoder.h"
#include "quadtree.h"

namespace mm::enc {
namespace {

// The cameras node k serves: the far node and the middle in-between of each
// arc it ends, where its blocks move the most and where they are seen with
// the most weight.
std::vector<Camera> node_targets(const FrameSource& source, const std::vector<std::size_t>& keys,
                                 std::size_t k) {
  std::vector<Camera> targets;
  const auto add_arc = [&](std::size_t a, std::size_t b) {
    targets.push_back(source.camera(k == a ? keys[b] : keys[a]));
    const std::size_t mid = (keys[a] + keys[b]) / 2;
    if (mid != keys[a] && mid != keys[b]) targets.push_back(source.camera(mid));
  };
  if (k > 0) add_arc(k - 1, k);
  if (k + 1 < keys.size()) add_arc(k, k + 1);
  return targets;
}

// With frame residuals, how coarse the geometry may be at a keyframe
// quality: the planes' disparity step and a factor on the quadtree's
// threshold. The blurrier the keyframes, the less a misplaced pixel costs
// and the more of the stream the maps are (orbit at quality 5: 24 of 36 KB,
// and no residual pays), so the planes coarsen as the quality falls. Bytes
// at equal PSNR against 1/4 px and threshold 1, orbit / walk (640x360,
// supersample 3, 48 frames; bench/results/geometry-step-2026-12-25):
//   q5:  4 px x4  -36.6 / -24.7 %  (8 px x4: -40.7 / -26.8 %, 0.2 dB below
//                                   the curve's lowest point)
//   q20: 4 px x4  -21.2 / -13.9 %  (2 px x2: -17.4 / -12.7 %)
//   q35: 2 px x2   -9.9 /  -6.7 %  (2 px x1: -8.4 / -7.3 %, 4 px x2: -4.6 / -5.0 %)
//   q50: 1 px x1   -0.9 /  -3.9 %  (2 px: +4.0 / -3.2 %, 1/2 px: -1.8 / -2.6 %)
//   q65: 1/4 px                    (1/2 px: +0.4 / -1.0 %, 1 px: +3.2 / -1.0 %)
//   q80: 1/4 px                    (1/2 px: -0.4 / +0.2 %, 1 px: +2.3 / +1.4 %)
//   q95: 1/4 px                    (1/2 px: +0.7 / +0.2 %)
// planarise_plan fits at settings.keyframe.quality; a --psnr-target or
// --bitrate search fits once per geometry_class it tries, so it ends on the
// stream a plain encode at the quality it found gives.
struct GeometryCoarseness {
  double step_px, threshold_scale;
};
GeometryCoarseness coarseness_for(int quality) {
  if (quality < 28) return {4.0, 4.0};
  if (quality < 43) return {2.0, 2.0};
  if (quality < 58) return {1.0, 1.0};
  return {0.25, 1.0};
}

// The arc from cams[0] to cams[1] as a motion_model 2 face drawing the two
// geometries, if every camera's params fit the syntax.
bool planar_face(const Camera cams[2], const std::vector<Camera>& inbetween, double unit, int width,
                 int height, const bs::NodeGeometry& geometry_a, const bs::NodeGeometry& geometry_b,
                 ArcEncoding& arc) {
  bs::Face face = arc.face;
  face.motion_model = bs::kMotionModelPlanar;
  face.source_count = 2;
  face.max_block_log2 = 0;
  for (int s = 0; s < 2; ++s)
    for (int j = 0; j < 2; ++j)
      if (!planar_params(cams[s], cams[j], unit, face.endpoints[std::size_t(s)][std::size_t(j)]))
        return false;
  std::vector<std::vector<bs::ProjectiveParams>> frames;
  for (const Camera& cam : inbetween) {
    std::vector<bs::ProjectiveParams> params(2);
    for (int s = 0; s < 2; ++s)
      if (!planar_params(cams[s], cam, unit, params[std::size_t(s)])) return false;
    frames.push_back(std::move(params));
  }
  // In the order they are written, as a decoder predicts them.
  FrameParamCoder coder(face, width, height);
  std::vector<std::array<std::uint8_t, 3>> shifts;
  for (std::size_t i = 0; i < frames.size(); ++i) shifts.push_back(coder.code(arc.t[i], 0, frames[i]));
  face.blocks.clear();
  for (std::uint8_t s = 0; s < 2; ++s)
    for (bs::Block b : (s == 0 ? geometry_a : geometry_b).blocks) {
      b.source = s;
      face.blocks.push_back(b);
    }
  arc.face = std::move(face);
  arc.projective = std::move(frames);
  arc.param_shifts = std::move(shifts);
  arc.stats.motion_model = bs::kMotionModelPlanar;
  return true;
}

bool coarsens(const SequenceSettings& settings) {
  return settings.frame_residuals && !settings.keyframe.lossless && !settings.alpha;
}

}  // namespace

int geometry_class(const SequenceSettings& settings, int quality) {
  if (!coarsens(settings)) return 0;
  const GeometryCoarseness c = coarseness_for(quality);
  return int(c.step_px * 16) * 64 + int(c.threshold_scale * 4);
}

std::vector<bs::NodeGeometry> planarise_plan(const FrameSource& source, const SequenceSettings& settings,
                                             KeyframePlan& plan,
                                             const std::function<void(std::size_t)>& done) {
  const std::vector<std::size_t>& keys = plan.keys;
  std::vector<RgbImage> colors(keys.size());
  std::vector<DepthImage> depths(keys.size());
  std::vector<const DepthImage*> depth_of;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    source.load(keys[k], colors[k], depths[k]);
    depth_of.push_back(&depths[k]);
  }
  NodeGeometrySettings gs;
  gs.threshold_px = settings.arc.threshold_px;
  // Frame residuals correct what a coarser plane misplaces for fewer bits
  // than the plane's precision costs in every GEOM; without them the
  // in-betweens keep 1/16 px.
  if (coarsens(settings)) {
    const GeometryCoarseness c = coarseness_for(settings.keyframe.quality);
    gs.disparity_step_px = c.step_px;
    gs.threshold_px *= c.threshold_scale;
  }
  gs.max_block_log2 = settings.geometry_max_block_log2;
  gs.unit = geometry_unit(depth_of);
  gs.alpha = settings.alpha;
  if (settings.rd_quadtree) {
    gs.rd_lambda = settings.arc.rd_lambda;
    gs.rd_max_error_px = settings.arc.rd_max_spread_px;
  }
  std::vector<bs::NodeGeometry> geometry(keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const SourceView view{&colors[k], &depths[k], source.camera(keys[k])};
    std::vector<float> weight;
    if (gs.rd_lambda > 0) {
      weight = misplacement_weight(colors[k]);
      gs.weight = &weight;
    }
    NodeGeometryStats stats;
    bs::NodeGeometry fitted = encode_node_geometry(view, node_targets(source, keys, k), gs, stats);
    fitted.node_id = std::uint32_t(k);
    // The faces draw what the decoder will read back: the planes as coded.
    bs::write_geometry(fitted, std::uint32_t(source.width), std::uint32_t(source.height), &geometry[k]);
    if (done) done(k);
  }
  // A still arc keeps its face without blocks (a copy of its first node);
  // an arc whose cameras the params cannot express keeps its own blocks.
  for (std::size_t k = 0; k < plan.arcs.size(); ++k) {
    if (plan.arcs[k].stats.still) continue;
    const Camera cams[2] = {source.camera(keys[k]), source.camera(keys[k + 1])};
    std::vector<Camera> inbetween;
    for (std::size_t f = keys[k] + 1; f < keys[k + 1]; ++f) inbetween.push_back(source.camera(f));
    planar_face(cams, inbetween, gs.unit, source.width, source.height, geometry[k], geometry[k + 1],
                plan.arcs[k]);
  }
  return geometry;
}

ArcEncoding encode_planar_arc(const SourceView& a, const SourceView& b, const std::vector<Camera>& inbetween,
                              const ArcSettings& settings, int geometry_max_block_log2,
                              std::vector<bs::NodeGeometry>* geometry) {
  ArcEncoding arc = encode_arc(a, b, inbetween, settings);
  if (arc.stats.still) return arc;
  NodeGeometrySettings gs;
  gs.threshold_px = settings.threshold_px;
  gs.max_block_log2 = geometry_max_block_log2;
  gs.unit = geometry_unit({a.depth, b.depth});
  std::vector<bs::NodeGeometry> coded(2);
  const SourceView* views[2] = {&a, &b};
  for (int s = 0; s < 2; ++s) {
    std::vector<Camera> targets = {views[1 - s]->camera};
    if (!inbetween.empty()) targets.push_back(inbetween[inbetween.size() / 2]);
    NodeGeometryStats stats;
    bs::NodeGeometry fitted = encode_node_geometry(*views[s], targets, gs, stats);
    fitted.node_id = std::uint32_t(s);
    bs::write_geometry(fitted, std::uint32_t(a.depth->width), std::uint32_t(a.depth->height),
                       &coded[std::size_t(s)]);
  }
  const Camera cams[2] = {a.camera, b.camera};
  if (planar_face(cams, inbetween, gs.unit, a.depth->width, a.depth->height, coded[0], coded[1], arc)) {
    arc.stats.blocks[0] = coded[0].blocks.size();
    arc.stats.blocks[1] = coded[1].blocks.size();
  }
  if (geometry) *geometry = std::move(coded);
  return arc;
}

}  // namespace mm::enc
