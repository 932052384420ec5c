// When each frame of a stream arriving in pieces can be output, in
// frame_index order (mmdec.h, mmdec_get_picture), and the stream's frame
// delay: the largest number of frames whose FRAM chunk has arrived while
// they cannot be output yet, because a frame before them has not arrived or
// a chunk they need has not.
//
// A frame needs its FRAM, the NODE or FACE it names and, for a face frame,
// the face's source NODEs (and its PTCH, which precedes the FRAM). The
// container rules (spec.md 3.3) guarantee all of them but the face's
// sources on arrival of the FRAM, so only those are waited for here.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "mm/bitstream/stream.h"

namespace mm::dec {

// What the caller attached to the piece of stream that completed a frame's
// FRAM chunk (MmdecDataProps).
struct PacketProps {
  std::int64_t timestamp = 0;
  void* user_data = nullptr;
};

class FrameSchedule {
 public:
  struct Entry {
    std::uint32_t frame_index = 0;
    PacketProps props;
  };

  // `resuming`: the stream continues after a seek, so output starts at the
  // first FRAM that arrives and frames before it are dropped.
  void reset(bool resuming);

  void node_arrived(std::uint32_t node_id);
  // `face`: the FACE chunk, whose source node ids are read here. A face that
  // cannot be read waits for nothing: decoding it reports the problem.
  void face_arrived(const bs::ChunkRef& face, std::uint32_t node_count);
  void frame_arrived(const bs::FrameRecord& frame, PacketProps props);
  // Nothing more will arrive: frames waiting for a node become ready
  // (decoding them reports the missing node), and after a seek frames that
  // were never resent are skipped.
  void end_of_stream();

  // Whether the frame's record has arrived along with everything it needs.
  bool frame_ready(const bs::FrameRecord& frame) const;
  // Whether face `face_id` has arrived along with its sources.
  bool face_ready(std::uint32_t face_id) const;

  bool has_ready() const { return !ready_.empty(); }
  const Entry& front() const { return ready_.front(); }
  void pop() { ready_.pop_front(); }
  bool ended() const { return ended_; }
  // All arrived frames delivered.
  bool empty() const { return ready_.empty() && waiting_.empty(); }
  std::size_t held() const { return waiting_.size(); }
  std::size_t max_held() const { return max_held_; }

 private:
  struct Waiting {
    Entry entry;
    bool face_frame = false;
    std::uint32_t face_id = 0;
  };
  bool ready(const Waiting& w) const { return !w.face_frame || face_ready(w.face_id); }
  void advance();

  bool resuming_ = false, ended_ = false;
  std::uint32_t next_ready_ = 0;  // the first frame not ready
  std::size_t max_held_ = 0;
  std::unordered_set<std::uint32_t> nodes_;
  std::unordered_map<std::uint32_t, std::array<std::uint32_t, 3>> face_nodes_;  // UINT32_MAX: none
  std::map<std::uint32_t, Waiting> waiting_;  // arrived, from next_ready_ on
  std::deque<Entry> ready_;                   // arrived, before next_ready_, not yet delivered
};

}  // namespace mm::dec
