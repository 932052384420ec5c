// One decoding context behind the C API (mmdec.h): a stream opened whole or
// sent in pieces. Both go through the same ChunkInput (so a stream is
// validated the same way and fails with the same message either way), a
// FrameSchedule puts its frames in output order, and a StreamDecoder decodes
// them. Pictures are decoded when they are asked for, so a frame waiting to
// be output costs its record, not its pixels.
#pragma once

#include <cstdint>
#include <string>

#include "chunk_input.h"
#include "frame_schedule.h"
#include "mm/common/image.h"
#include "stream_decoder.h"

namespace mm::dec {

class StreamSession {
 public:
  struct Options {
    int threads = 1;
    std::uint64_t max_pixels = 0;       // 0: only the spec's limits
    std::uint32_t max_frame_delay = 0;  // 0: no limit
  };
  enum class Status {
    ok,
    again,    // get: more data is needed; send: get the pictures ready first
    end,      // every frame has been delivered
    failed,   // the stream (or the frame) is invalid: a new message in `error`
    stopped,  // it failed before; `error` is left as it was
    misuse,   // the call does not fit the session's state: a message in `error`
  };

  explicit StreamSession(const Options& options);
  StreamSession(const StreamSession&) = delete;  // the decoder points at the input's records
  StreamSession& operator=(const StreamSession&) = delete;

  // mmdec_open: the whole stream, its size known. False with the error.
  bool open_whole(const std::uint8_t* data, std::size_t size, std::string& error);
  bool whole() const { return whole_; }

  // Streaming. Errors in the stream are final: every later send or drain
  // gives `stopped`, get gives the pictures that were ready, then `stopped`.
  Status send(const std::uint8_t* data, std::size_t size, const PacketProps& props, std::string& error);
  Status drain(std::string& error);
  // Decodes the next picture in frame_index order without delivering it:
  // pop_picture() once it has been handed out, so that a failure to hand it
  // out leaves it next. A frame that cannot be decoded ends the stream.
  Status peek_picture(RgbImage& out, FrameSchedule::Entry& which, std::string& error);
  void pop_picture() { schedule_.pop(); }
  // Forgets the stream: the next byte sent is its first.
  void flush();
  // The stream goes on with the chunk at `offset` (a chunk boundary past
  // SEQH); output resumes at the first FRAM that arrives. False if SEQH has
  // not arrived or `offset` is before its end.
  bool seek(std::uint64_t offset);

  // Random access to what has arrived; `again` for what may still arrive.
  // Errors here do not end the stream.
  Status decode_frame(std::uint32_t index, RgbImage& out, std::string& error);
  Status synthesize(std::uint32_t face_id, std::uint32_t t, std::uint32_t t2, RgbImage& out,
                    std::string& error);
  // Streaming: only the faces whose records have all arrived serve.
  Status synthesize_camera(const ViewCamera& camera, RgbImage& out, CameraPlacement& where,
                           std::string& error);
  Status motion_extent(std::uint32_t face_id, std::uint32_t ta, std::uint32_t tb, double& pixels,
                       std::string& error);

  const bs::StreamScanner& records() const { return input_.scanner(); }
  // Streams with alpha: the alpha plane of the last picture decoded.
  const std::vector<std::uint8_t>& alpha() const { return decoder_.alpha(); }
  // mmdec_get_frame_delay: the stream's frame delay once it has been seen
  // whole, else the bound the settings and the header give; -1 before SEQH.
  std::int64_t frame_delay() const;

 private:
  bool accept(const bs::ChunkRef& chunk, std::string& error);
  bool open() const { return !whole_ && !ended_ && !failed_; }  // more may arrive

  Options options_;
  ChunkInput input_;
  FrameSchedule schedule_;
  StreamDecoder decoder_;
  ChunkInput::OnChunk on_chunk_;
  PacketProps props_;  // of the piece being taken
  bool whole_ = false, drained_ = false, ended_ = false, failed_ = false, decode_failed_ = false;
};

}  // namespace mm::dec
