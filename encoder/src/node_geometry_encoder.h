// The encoder's side of node geometry (GEOM, motion_model 2): one quadtree of
// planar blocks per keyframe, fitted to its depth, split until every block
// lands within a bound of its pixels' exact positions in every camera the
// node serves, as the decoder's own arithmetic places it.
#pragma once

#include <vector>

#include "mm/bitstream/node_geometry.h"
#include "mm/common/camera.h"
#include "mm/encoder/source.h"
#include "projective_model.h"

namespace mm::enc {

struct NodeGeometrySettings {
  double threshold_px = 1.0;  // largest distance of a pixel from its exact position, any target
  int max_block_log2 = 7;
  double unit = 1.0;   // the disparity (1 / depth) of one plane step, sequence-wide
  bool alpha = false;  // transparent pixels (kTransparentDepth) get no block
  // The coarsest plane precision whose one step moves no pixel by more than
  // this in any target (precision_shift).
  double disparity_step_px = 1.0 / 16;
  // > 0: the partition by rate and distortion at this exchange rate (squared
  // error per bit) instead of by threshold_px: a block stays whole unless its
  // children's misplacement error (weighted per pixel by `weight`, see
  // misplacement_weight()) plus their bits cost less, and never stays whole
  // beyond rd_max_error_px.
  double rd_lambda = 0;
  const std::vector<float>* weight = nullptr;
  double rd_block_bits = 10, rd_empty_bits = 1;
  double rd_max_error_px = 4.0;
};

struct NodeGeometryStats {
  std::size_t blocks = 0, pixels = 0;
  double max_error_px = 0;  // over the blocks kept whole above size 1
  int precision_shift = 0;
};

// `targets`: the cameras of the frames (or nodes) the node is a source for;
// a few well-spread ones suffice, the farthest matter most.
bs::NodeGeometry encode_node_geometry(const SourceView& node, const std::vector<Camera>& targets,
                                      const NodeGeometrySettings& settings, NodeGeometryStats& stats);

// The plane-step unit for a sequence of keyframes: robust to a few extreme
// pixels (parallax_unit over a sample of their disparities).
double geometry_unit(const std::vector<const DepthImage*>& depths);

// Params that take `source`'s pixels to `target` for disparities in `unit`
// steps; false if they exceed the syntax's bounds.
bool planar_params(const Camera& source, const Camera& target, double unit, bs::ProjectiveParams& out);

}  // namespace mm::enc
