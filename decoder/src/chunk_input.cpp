#include "chunk_input.h"

#include <algorithm>

namespace mm::dec {
namespace {

constexpr std::size_t kChunkHeader = 12;  // chunk_size, chunk_type ... chunk_crc: the framing
// pending_ keeps its capacity for the next chunk up to this; a larger buffer
// (one huge chunk) is given back.
constexpr std::size_t kReusedCapacity = 1 << 16;

}  // namespace

void ChunkInput::append(const std::uint8_t*& data, std::size_t& size, std::size_t want) {
  const std::size_t n = std::min(size, want);
  pending_.insert(pending_.end(), data, data + n);
  data += n;
  size -= n;
}

bool ChunkInput::complete(const std::uint8_t* bytes, std::size_t n, const OnChunk& on_chunk,
                          std::string& error) {
  const bool from_pending = bytes == pending_.data();
  bs::ChunkRef header;
  std::string ignored;
  bs::StreamScanner::chunk_header(bytes, offset_, header, ignored);  // its size was checked before
  const std::uint8_t* at = bytes;
  if (bs::StreamScanner::keeps_payload(header.type)) {
    if (from_pending) {
      pending_.shrink_to_fit();
      kept_.push_back(std::move(pending_));
      pending_ = {};
    } else {
      kept_.emplace_back(bytes, bytes + n);
    }
    at = kept_.back().data();
  }
  bs::ChunkRef accepted;
  // The callback reads the payload, which may still be in pending_: it is
  // emptied only after.
  const bool ok = scanner_.add_chunk(at, offset_, error, &accepted) && on_chunk(accepted, error);
  if (from_pending) {
    if (pending_.capacity() > kReusedCapacity) pending_ = {};
    pending_.clear();
  }
  offset_ += n;
  return ok;
}

bool ChunkInput::add(const std::uint8_t* data, std::size_t size, const OnChunk& on_chunk,
                     std::string& error) {
  while (size > 0) {
    if (!have_file_header_) {
      append(data, size, bs::kFileHeaderSize - pending_.size());
      if (!bs::StreamScanner::signature_possible(pending_.data(), pending_.size(), error)) return false;
      if (pending_.size() < bs::kFileHeaderSize) continue;
      if (!scanner_.file_header(pending_.data(), error)) return false;
      have_file_header_ = true;
      offset_ = bs::kFileHeaderSize;
      pending_.clear();
      continue;
    }
    if (pending_.empty() && size >= kChunkHeader) {
      // The common case: read the chunk where it is if the piece holds it.
      if (!bs::StreamScanner::chunk_header(data, offset_, chunk_, error)) return false;
      const std::size_t n = kChunkHeader + chunk_.size;
      if (size >= n) {
        if (!complete(data, n, on_chunk, error)) return false;
        data += n;
        size -= n;
        continue;
      }
      append(data, size, size);  // the rest of the piece: the chunk goes on in the next one
      continue;
    }
    if (pending_.size() < kChunkHeader) {
      append(data, size, kChunkHeader - pending_.size());
      if (pending_.size() < kChunkHeader) continue;
      if (!bs::StreamScanner::chunk_header(pending_.data(), offset_, chunk_, error)) return false;
    }
    append(data, size, kChunkHeader + chunk_.size - pending_.size());
    if (pending_.size() == kChunkHeader + chunk_.size &&
        !complete(pending_.data(), pending_.size(), on_chunk, error))
      return false;
  }
  return true;
}

bool ChunkInput::finish(std::string& error) {
  return scanner_.finish(pending_.data(), pending_.size(), have_file_header_ ? offset_ : 0, error);
}

void ChunkInput::restart(bs::StreamScanner::Limits limits) {
  limits_ = limits;
  scanner_ = bs::StreamScanner(limits);
  have_file_header_ = false;
  offset_ = 0;
  pending_ = {};
  kept_.clear();
}

bool ChunkInput::resume_at(std::uint64_t offset) {
  if (!scanner_.has_header() || offset < scanner_.header_end()) return false;
  scanner_.resume();
  offset_ = offset;
  pending_ = {};
  kept_.clear();
  return true;
}

}  // namespace mm::dec
