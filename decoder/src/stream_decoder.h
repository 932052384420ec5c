// Decodes frames of a stream in any order from the records a
// bs::StreamScanner has accepted (a whole stream, or the part of one that has
// arrived): the record a frame names, then the nodes and face it needs (kept
// in small caches, so playing in order decodes each keyframe and block list
// once).
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "camera_view.h"
#include "mm/bitstream/node_geometry.h"
#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "mm/common/image.h"
#include "mm/core/synthesize.h"

namespace mm::dec {

class StreamDecoder {
 public:
  // The records to decode from; they must outlive the decoder's use of them.
  explicit StreamDecoder(const bs::StreamScanner& records) : records_(&records) {}

  bool decode_frame(std::uint32_t index, RgbImage& out, std::string& error);
  // `exact`: the frame's own projective params, if it carries them.
  bool synthesize_view(std::uint32_t face_id, std::uint32_t t, RgbImage& out, std::string& error,
                       const std::vector<bs::ProjectiveParams>* exact = nullptr, std::uint32_t t2 = 0);
  // mmdec_synthesize_camera: the view of `camera` from the face that serves
  // it best among those `usable` accepts (camera_view.h); `where` receives
  // the face, its weights and the params chosen.
  bool synthesize_camera(const ViewCamera& camera, const std::function<bool(std::uint32_t)>& usable,
                         RgbImage& out, CameraPlacement& where, std::string& error);
  // mmdec_motion_extent: the longest path of a block of face `face_id`
  // between the views at ta and tb (motion_extent.h).
  bool motion_extent(std::uint32_t face_id, std::uint32_t ta, std::uint32_t tb, double& pixels,
                     std::string& error);
  // After the records were replaced (a restarted or resumed stream): the
  // cached nodes and faces may no longer be theirs.
  void clear_caches();
  // Streams with alpha (spec.md 5.8): the alpha plane of the picture the last
  // successful decode_frame or synthesize_view made (width * height values,
  // 255 = object, 0 = transparent); empty for other streams.
  const std::vector<std::uint8_t>& alpha() const { return alpha_; }

  int threads = 1;

 private:
  const bs::SequenceHeader& header() const { return records_->header(); }
  struct NodePicture {
    RgbImage image;
    std::vector<std::uint8_t> alpha;  // streams with alpha only
    int depth = 0;                    // predicted keyframes in its chain (spec.md 5.6.3)
  };
  // A node about to be decoded, and for a predicted keyframe its reference.
  struct ChainLink {
    std::uint32_t id = 0;
    const bs::ChunkRef* chunk = nullptr;
    bs::Node node;
    bs::PredictedKeyframe predicted;  // points into node.payload
  };
  using NodeRef = std::shared_ptr<const NodePicture>;
  NodeRef node_image(std::uint32_t id, std::string& error);
  NodeRef cached_node(std::uint32_t id) const;
  // Parses node `id` and, when it is predicted, checks its reference
  // against the stream (spec.md 5.6.3).
  bool parse_link(std::uint32_t id, ChainLink& link, std::string& error) const;
  // Streams with alpha: RGB 0 wherever alpha is 0.
  void clear_transparent(RgbImage& out) const;
  const bs::Face* face(std::uint32_t id, std::string& error);
  bool gather_geometry(const bs::ChunkRef& face_chunk, bs::Face& face, std::string& error);
  // Node `node`'s parsed geometry (GEOM), from the cache or read into it;
  // errors start with `who`, the chunk that wants it.
  const bs::NodeGeometry* geometry(std::uint32_t node, const std::string& who, std::string& error);

  const bs::StreamScanner* records_;
  std::deque<std::pair<std::uint32_t, NodeRef>> nodes_;  // most recent last
  std::deque<std::pair<std::uint32_t, bs::Face>> faces_;
  std::deque<std::pair<std::uint32_t, bs::NodeGeometry>> geometries_;  // by node, most recent last
  core::SynthesisScratch scratch_;
  RgbImage mosaic_;      // a hole patch's decoded tiles
  RgbImage prediction_;  // a predicted keyframe's prediction
  RgbImage residual_;    // a residual's decoded picture (predicted keyframes, RESD)
  std::vector<std::uint8_t> alpha_;
};

}  // namespace mm::dec
