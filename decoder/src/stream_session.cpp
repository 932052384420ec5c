#include "stream_session.h"

#include <algorithm>

#include "mm/bitstream/byte_io.h"

namespace mm::dec {
namespace {

std::uint32_t record_id(const bs::ChunkRef& c) {
  return bs::ByteReader(c.payload, c.size).u32();  // node_id, face_id or frame_index
}

bool is(const bs::ChunkRef& c, const char* type) {
  return std::equal(c.type.begin(), c.type.end(), type);
}

}  // namespace

StreamSession::StreamSession(const Options& options)
    : options_(options),
      input_({.max_pixels = options.max_pixels}),
      decoder_(input_.scanner()),
      on_chunk_([this](const bs::ChunkRef& c, std::string& error) { return accept(c, error); }) {
  decoder_.threads = options.threads;
}

bool StreamSession::accept(const bs::ChunkRef& c, std::string& error) {
  if (is(c, "NODE")) {
    schedule_.node_arrived(record_id(c));
  } else if (is(c, "FACE")) {
    schedule_.face_arrived(c, records().header().node_count);
  } else if (is(c, "FRAM")) {
    const std::uint32_t index = record_id(c);
    schedule_.frame_arrived(*records().frame(index), props_);
    // An application limit, like max_pixels: the stream is refused where it
    // would make more frames wait, whether it is sent whole or in pieces.
    if (options_.max_frame_delay && schedule_.held() > options_.max_frame_delay)
      return error = "FRAM chunk at offset " + std::to_string(c.offset) + " (frame " + std::to_string(index) +
                     "): frame delay " + std::to_string(schedule_.held()) +
                     " exceeds the configured max_frame_delay " + std::to_string(options_.max_frame_delay),
             false;
  }
  return true;
}

bool StreamSession::open_whole(const std::uint8_t* data, std::size_t size, std::string& error) {
  whole_ = true;
  input_.restart({.stream_size = size, .max_pixels = options_.max_pixels});
  if (!input_.add(data, size, on_chunk_, error) || !input_.finish(error)) return failed_ = true, false;
  drained_ = ended_ = true;
  schedule_.end_of_stream();
  return true;
}

StreamSession::Status StreamSession::send(const std::uint8_t* data, std::size_t size,
                                          const PacketProps& props, std::string& error) {
  if (whole_) return error = "the context was opened with mmdec_open: it takes no data", Status::misuse;
  if (failed_) return Status::stopped;
  if (drained_) return error = "data sent after the end of the stream", Status::misuse;
  if (size == 0) return Status::ok;
  // Pictures ready first: a caller that only sends cannot pile them up.
  if (schedule_.has_ready()) return Status::again;
  props_ = props;
  try {
    if (!input_.add(data, size, on_chunk_, error)) return failed_ = true, Status::failed;
  } catch (...) {
    failed_ = true;  // part of the piece was taken: the input cannot go on
    throw;
  }
  return Status::ok;
}

StreamSession::Status StreamSession::drain(std::string& error) {
  if (whole_) return error = "the context was opened with mmdec_open: it takes no data", Status::misuse;
  if (failed_) return Status::stopped;
  if (ended_) return Status::ok;
  drained_ = true;
  if (!input_.finish(error)) return failed_ = true, Status::failed;
  ended_ = true;
  schedule_.end_of_stream();
  return Status::ok;
}

StreamSession::Status StreamSession::peek_picture(RgbImage& out, FrameSchedule::Entry& which,
                                                  std::string& error) {
  if (decode_failed_) return Status::stopped;
  if (schedule_.has_ready()) {
    which = schedule_.front();
    if (!decoder_.decode_frame(which.frame_index, out, error))
      return failed_ = decode_failed_ = true, Status::failed;
    return Status::ok;
  }
  if (failed_) return Status::stopped;
  return ended_ ? Status::end : Status::again;
}

void StreamSession::flush() {
  if (whole_) return;  // nothing is buffered
  input_.restart();
  schedule_.reset(false);
  decoder_.clear_caches();
  drained_ = ended_ = failed_ = decode_failed_ = false;
}

bool StreamSession::seek(std::uint64_t offset) {
  if (whole_ || !input_.resume_at(offset)) return false;
  schedule_.reset(true);
  decoder_.clear_caches();
  drained_ = ended_ = failed_ = decode_failed_ = false;
  return true;
}

StreamSession::Status StreamSession::decode_frame(std::uint32_t index, RgbImage& out, std::string& error) {
  if (open()) {
    if (!records().has_header()) return Status::again;
    const bs::FrameRecord* f = index < records().header().frame_count ? records().frame(index) : nullptr;
    if (index < records().header().frame_count && (!f || !schedule_.frame_ready(*f))) return Status::again;
  }
  return decoder_.decode_frame(index, out, error) ? Status::ok : Status::failed;
}

StreamSession::Status StreamSession::synthesize(std::uint32_t face_id, std::uint32_t t, std::uint32_t t2,
                                                RgbImage& out, std::string& error) {
  if (open()) {
    if (!records().has_header()) return Status::again;
    if (face_id < records().header().face_count && !schedule_.face_ready(face_id)) return Status::again;
  }
  return decoder_.synthesize_view(face_id, t, out, error, nullptr, t2) ? Status::ok : Status::failed;
}

StreamSession::Status StreamSession::synthesize_camera(const ViewCamera& camera, RgbImage& out,
                                                       CameraPlacement& where, std::string& error) {
  if (open() && !records().has_header()) return Status::again;
  const auto usable = [&](std::uint32_t id) { return !open() || schedule_.face_ready(id); };
  return decoder_.synthesize_camera(camera, usable, out, where, error) ? Status::ok : Status::failed;
}

StreamSession::Status StreamSession::motion_extent(std::uint32_t face_id, std::uint32_t ta, std::uint32_t tb,
                                                   double& pixels, std::string& error) {
  if (open()) {
    if (!records().has_header()) return Status::again;
    if (face_id < records().header().face_count && !schedule_.face_ready(face_id)) return Status::again;
  }
  return decoder_.motion_extent(face_id, ta, tb, pixels, error) ? Status::ok : Status::failed;
}

std::int64_t StreamSession::frame_delay() const {
  if (!records().has_header()) return -1;
  if (ended_ && !records().resumed()) return std::int64_t(schedule_.max_held());
  // Records may come in any order (spec.md 3.3): all frames can wait.
  std::int64_t bound = records().header().frame_count;
  if (options_.max_frame_delay) bound = std::min<std::int64_t>(bound, options_.max_frame_delay);
  return bound;
}

}  // namespace mm::dec
