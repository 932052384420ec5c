// A stream sent in pieces of any size (a piece may end anywhere, even inside
// a chunk's 12 framing bytes), cut into whole chunks for bs::StreamScanner in
// exactly the order and with exactly the checks scan_stream() applies to a
// whole stream, so both report the same error for the same stream.
//
// The pieces are the caller's: the bytes of the chunks the scanner keeps
// pointing into (NODE, FACE, PTCH, INDX) are copied, each into a buffer of
// its own; other chunks are read where they are when a piece holds them
// whole. Buffers grow with the bytes that actually arrive, never with the
// size a chunk header claims.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "mm/bitstream/stream.h"

namespace mm::dec {

class ChunkInput {
 public:
  // Called with each chunk the scanner has accepted; false (with a message)
  // rejects the stream there.
  using OnChunk = std::function<bool(const bs::ChunkRef&, std::string&)>;

  explicit ChunkInput(bs::StreamScanner::Limits limits) : limits_(limits), scanner_(limits) {}

  // False with the error at the first invalid chunk; the input must then be
  // restarted or resumed before it takes more.
  bool add(const std::uint8_t* data, std::size_t size, const OnChunk& on_chunk, std::string& error);
  // The end of the stream (bs::StreamScanner::finish).
  bool finish(std::string& error);
  // Forgets the stream: the next byte is its first.
  void restart() { restart(limits_); }
  void restart(bs::StreamScanner::Limits limits);
  // The stream continues with the chunk at `offset`, a chunk boundary past
  // SEQH; the records before it are forgotten. False (nothing changed) if
  // SEQH has not arrived or `offset` is before its end.
  bool resume_at(std::uint64_t offset);

  const bs::StreamScanner& scanner() const { return scanner_; }

 private:
  void append(const std::uint8_t*& data, std::size_t& size, std::size_t want);
  // The whole chunk of `n` bytes at offset_, in `bytes` (pending_ or a piece).
  bool complete(const std::uint8_t* bytes, std::size_t n, const OnChunk& on_chunk, std::string& error);

  bs::StreamScanner::Limits limits_;
  bs::StreamScanner scanner_;
  bool have_file_header_ = false;
  std::uint64_t offset_ = 0;                    // of pending_'s first byte, or of the next byte
  std::vector<std::uint8_t> pending_;           // an incomplete file header or chunk
  bs::ChunkRef chunk_;                          // pending_'s chunk, once its 12 framing bytes are in
  std::deque<std::vector<std::uint8_t>> kept_;  // chunks the scanner points into
};

}  // namespace mm::dec
