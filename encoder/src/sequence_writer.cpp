#include "sequence_writer.h"

#include <algorithm>
#include <tuple>

#include "mm/bitstream/predicted_keyframe.h"
#include "mm/bitstream/stream.h"
#include "record_fields.h"

namespace mm::enc {
namespace {

// Bytes that `write` adds to the stream.
template <class Write>
std::size_t bytes_written(const bs::StreamWriter& writer, Write&& write) {
  const std::size_t before = writer.size();
  write();
  return writer.size() - before;
}

// Keyframe `k` of the plan (frame `frame`) and its frame record.
void write_node(bs::StreamWriter& writer, const FrameSource& source, std::size_t k, std::size_t frame,
                const EncodedKeyframe& coded, const std::vector<bs::NodeGeometry>& geometry,
                SequenceStats& stats) {
  bs::Node node;
  node.node_id = std::uint32_t(k);
  node.frame_index = std::uint32_t(frame);
  node.camera = node_camera(source.camera(frame));
  if (source.lattice) std::tie(node.lattice_col, node.lattice_row) = source.lattice(frame);
  node.keyframe_codec = coded.codec;
  node.payload = coded.payload;
  node.alpha = coded.alpha;
  const std::size_t node_bytes = bytes_written(writer, [&] { writer.node(node); });
  stats.bytes_keyframes += node_bytes;
  if (coded.codec == bs::kKeyframePredicted) stats.bytes_predicted_keyframes += node_bytes;
  stats.bytes_other +=
      bytes_written(writer, [&] { writer.frame(bs::node_frame(std::uint32_t(frame), std::uint32_t(k))); });
  // After the keyframe's own frame record, so a player shows the keyframe
  // before it has the geometry that only the faces need.
  if (k < geometry.size()) {
    stats.bytes_maps += bytes_written(writer, [&] { writer.geometry(geometry[k]); });
    // A node's blocks are counted once, here, not in every face that draws them.
    stats.geometry_blocks += geometry[k].blocks.size();
    stats.blocks += geometry[k].blocks.size();
    for (const bs::Block& b : geometry[k].blocks) {
      const int size = 1 << b.size_log2;
      stats.block_pixels +=
          std::size_t(std::min(size, source.width - b.x)) * std::size_t(std::min(size, source.height - b.y));
    }
  }
}

// Frame `f`, the `i`-th in-between of `arc`, preceded by its hole patch and
// residual if it has them.
void write_face_frame(bs::StreamWriter& writer, std::size_t f, std::size_t i, const bs::Face& face,
                      const ArcEncoding& arc, const Corrections& corrections, SequenceStats& stats) {
  bs::FrameRecord record =
      bs::face_frame(std::uint32_t(f), face.face_id, arc.t[i],
                     bs::uses_projective_params(face.motion_model) ? arc.projective[i]
                                                                   : std::vector<bs::ProjectiveParams>{});
  if (i < arc.param_shifts.size()) {
    record.params_coded = true;
    record.param_shifts = arc.param_shifts[i];
  }
  if (f < corrections.size() && corrections[f].patch) {
    stats.bytes_holes += bytes_written(writer, [&] { writer.patch(*corrections[f].patch); });
    record.hole_patch_count |= bs::kFramePatched;
  }
  if (f < corrections.size() && corrections[f].residual) {
    const std::size_t bytes = bytes_written(writer, [&] { writer.residual(*corrections[f].residual); });
    stats.bytes_residuals += bytes;
    if (corrections[f].sent) stats.bytes_sent_pixels += bytes;
    record.hole_patch_count |= bs::kFrameResidual;
  }
  stats.bytes_other += bytes_written(writer, [&] { writer.frame(record); });
}

void count_arc(const ArcEncoding& arc, SequenceStats& stats) {
  const bool planar = arc.face.motion_model == bs::kMotionModelPlanar;
  stats.blocks += planar ? 0 : arc.face.blocks.size();
  stats.block_pixels += planar ? 0 : arc.stats.pixels;
  stats.quadratic_blocks += arc.stats.quadratic_blocks;
  stats.projective_faces += arc.stats.motion_model == 1;
  stats.planar_faces += arc.face.motion_model == bs::kMotionModelPlanar;
  stats.priority_violations += arc.stats.priority_violations;
}

// The face of the arc from keyframe k - 1 to keyframe k, and its in-between
// frames.
void write_arc(bs::StreamWriter& writer, const SequenceSettings& settings, const KeyframePlan& plan,
               std::size_t k, const Corrections& corrections, SequenceStats& stats) {
  const ArcEncoding& arc = plan.arcs[k - 1];
  const std::size_t a = plan.keys[k - 1], b = plan.keys[k];
  bs::Face face = arc.face;
  face.face_id = std::uint32_t(k - 1);
  face.node_ids = {std::uint32_t(k - 1), std::uint32_t(k), 0};
  face.resampling = settings.bilinear ? 1 : 0;
  stats.bytes_maps += bytes_written(writer, [&] { writer.face(face, settings.zstd_level); });
  for (std::size_t f = a + 1; f < b; ++f)
    write_face_frame(writer, f, f - a - 1, face, arc, corrections, stats);
  count_arc(arc, stats);
}

}  // namespace

std::vector<std::uint8_t> write_stream(const FrameSource& source, const SequenceSettings& settings,
                                       const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                                       const std::vector<bs::NodeGeometry>& geometry, SequenceStats& stats,
                                       const Corrections& corrections) {
  const std::vector<std::size_t>& keys = plan.keys;
  bs::SequenceHeader header =
      sequence_header(source, settings.fps_num, settings.fps_den, keys.size(), plan.arcs.size());
  header.alpha = settings.alpha;
  bs::StreamWriter writer(header);
  stats.bytes_keyframes = stats.bytes_maps = stats.bytes_other = stats.bytes_holes = 0;
  stats.bytes_residuals = stats.bytes_sent_pixels = 0;
  stats.bytes_predicted_keyframes = 0;
  stats.blocks = stats.block_pixels = stats.quadratic_blocks = stats.projective_faces = 0;
  stats.planar_faces = stats.geometry_blocks = 0;
  stats.priority_violations = 0;
  write_node(writer, source, 0, keys[0], coded[0], geometry, stats);
  for (std::size_t k = 1; k < keys.size(); ++k) {
    write_node(writer, source, k, keys[k], coded[k], geometry, stats);
    write_arc(writer, settings, plan, k, corrections, stats);
  }
  // A camera that has stopped: the remaining frames show the last keyframe.
  const std::size_t before = writer.size();
  for (std::size_t f = keys.back() + 1; f < source.frame_count; ++f)
    writer.frame(bs::node_frame(std::uint32_t(f), std::uint32_t(keys.size() - 1)));
  std::vector<std::uint8_t> bytes = writer.finish();
  stats.bytes_other += bytes.size() - before + bs::kFileHeaderSize;
  stats.bytes_total = bytes.size();
  return bytes;
}

}  // namespace mm::enc
