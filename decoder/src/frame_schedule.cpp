#include "frame_schedule.h"

#include <algorithm>

#include "mm/bitstream/byte_io.h"

namespace mm::dec {
namespace {

constexpr std::uint32_t kNoNode = UINT32_MAX;

}  // namespace

void FrameSchedule::reset(bool resuming) {
  *this = FrameSchedule{};
  resuming_ = resuming;
}

void FrameSchedule::node_arrived(std::uint32_t node_id) {
  nodes_.insert(node_id);
  advance();
}

void FrameSchedule::face_arrived(const bs::ChunkRef& face, std::uint32_t node_count) {
  // The start of face() (spec.md 3.6): face_id, source_count, node_ids.
  bs::ByteReader r(face.payload, face.size);
  const std::uint32_t face_id = r.u32();
  const std::uint32_t sources = r.u8();
  std::array<std::uint32_t, 3> ids = {kNoNode, kNoNode, kNoNode};
  if (r.ok() && (sources == 2 || sources == 3))
    for (std::uint32_t s = 0; s < sources; ++s) {
      const std::uint32_t id = r.u32();
      if (r.ok() && id < node_count) ids[s] = id;
    }
  face_nodes_[face_id] = ids;
}

void FrameSchedule::frame_arrived(const bs::FrameRecord& frame, PacketProps props) {
  if (resuming_) {
    next_ready_ = frame.frame_index;
    resuming_ = false;
  }
  if (frame.frame_index < next_ready_) return;  // before the point a seek resumed at
  waiting_[frame.frame_index] = {{frame.frame_index, props}, frame.type == bs::FrameType::face, frame.ref_id};
  advance();
  max_held_ = std::max(max_held_, waiting_.size());
}

void FrameSchedule::end_of_stream() {
  ended_ = true;
  advance();
}

bool FrameSchedule::face_ready(std::uint32_t face_id) const {
  const auto it = face_nodes_.find(face_id);
  if (it == face_nodes_.end()) return ended_;
  if (ended_) return true;
  for (std::uint32_t id : it->second)
    if (id != kNoNode && !nodes_.contains(id)) return false;
  return true;
}

bool FrameSchedule::frame_ready(const bs::FrameRecord& frame) const {
  return frame.type != bs::FrameType::face || face_ready(frame.ref_id);
}

void FrameSchedule::advance() {
  // In order: a frame is output only after every frame before it. At the
  // end of the stream every frame left is ready, and gaps (frames a seek
  // skipped) are passed over.
  while (!waiting_.empty()) {
    const auto it = waiting_.begin();
    if (!ended_ && (it->first != next_ready_ || !ready(it->second))) break;
    ready_.push_back(it->second.entry);
    next_ready_ = it->first + 1;
    waiting_.erase(it);
  }
}

}  // namespace mm::dec
