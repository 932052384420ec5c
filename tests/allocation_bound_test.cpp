// Allocation amplification (spec.md 4.2 and 9): a block list of a
// few bytes that declares a huge block_count or content_size, within the
// limits of 4.1, must be refused or parsed without allocating more than its
// bytes justify. This program counts every operator new; a request above
// 1 GB fails at once (std::bad_alloc) rather than touching the memory.
#include <gtest/gtest.h>
#include <zstd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "mm/bitstream/block_list.h"
#include "mm/bitstream/byte_io.h"

namespace {

std::atomic<std::size_t> g_total{0}, g_largest{0};
constexpr std::size_t kRefused = std::size_t(1) << 30;

void* counted(std::size_t n) {
  g_total += n;
  std::size_t largest = g_largest.load();
  while (n > largest && !g_largest.compare_exchange_weak(largest, n)) {
  }
  if (n >= kRefused) throw std::bad_alloc();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t n) {
  return counted(n);
}
void* operator new[](std::size_t n) {
  return counted(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

constexpr std::size_t kBound = std::size_t(64) << 20;  // 64 MB
constexpr std::uint32_t kSide = 16384;                 // the largest frame (kMaxDimension)

struct Parsed {
  bool ok = false;
  std::string error;
  std::size_t total = 0, largest = 0;  // bytes requested from operator new
};

// read_block_list on `payload` for a three-source 16384 x 16384 face, where
// ContentLimit allows about 4e10 bytes of content and block_count 3 * 2^28.
Parsed parse(const std::vector<std::uint8_t>& payload) {
  mm::bs::Face face;
  face.source_count = 3;
  face.motion_model = 1;
  face.max_block_log2 = 8;
  Parsed r;
  g_total = 0;
  g_largest = 0;
  try {
    r.ok = mm::bs::read_block_list(payload.data(), payload.size(), kSide, kSide, face, r.error);
  } catch (const std::bad_alloc&) {
    r.error = "std::bad_alloc";
  }
  r.total = g_total;
  r.largest = g_largest;
  std::printf("%zu-byte block list: %s; largest allocation %zu bytes, %zu in all\n", payload.size(),
              r.ok ? "accepted" : r.error.c_str(), r.largest, r.total);
  return r;
}

std::vector<std::uint8_t> header(std::uint64_t block_count, std::uint64_t content_size) {
  mm::bs::ByteWriter w;
  w.leb128(block_count);
  w.leb128(content_size);
  return w.data();
}

// A zstd frame that declares `content_size` (Single_Segment, 8-byte
// Frame_Content_Size) and holds `rle_blocks` RLE blocks of 128 KiB of `byte`.
std::vector<std::uint8_t> rle_frame(std::uint64_t content_size, int rle_blocks, std::uint8_t byte = 0) {
  std::vector<std::uint8_t> f = {0x28, 0xB5, 0x2F, 0xFD, 0xE0};
  for (int i = 0; i < 8; ++i) f.push_back(std::uint8_t(content_size >> (8 * i)));
  for (int b = 0; b < rle_blocks; ++b) {
    const std::uint32_t h =
        (std::uint32_t(ZSTD_BLOCKSIZE_MAX) << 3) | (1u << 1) | (b + 1 == rle_blocks ? 1u : 0u);
    f.insert(f.end(), {std::uint8_t(h), std::uint8_t(h >> 8), std::uint8_t(h >> 16), byte});
  }
  return f;
}

std::vector<std::uint8_t> concat(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

TEST(AllocationBound, AHugeContentSizeFromAFewBytesIsRefusedBeforeTheBufferIsSized) {
  const std::uint64_t block_count = 3ull << 28;  // the most 4.1 allows here
  const std::uint64_t content_size = 1024 + 48 * block_count;
  const auto payload = concat(header(block_count, content_size), rle_frame(content_size, 1));
  ASSERT_LT(payload.size(), 40u);
  const Parsed r = parse(payload);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "block list zstd frame is corrupt");
  EXPECT_LT(r.largest, kBound) << r.error;
  EXPECT_LT(r.total, kBound);
}

// A frame that can produce its content_size (RLE blocks of 128 KiB) is
// decompressed; its buffer is what those bytes make, 32768 times their size
// at most, and the bogus content is then rejected.
TEST(AllocationBound, TheContentBufferIsBoundedByWhatTheFrameCanProduce) {
  const int blocks = 100;
  const std::uint64_t content_size = std::uint64_t(blocks) * ZSTD_BLOCKSIZE_MAX;
  const auto frame = rle_frame(content_size, blocks);
  const auto payload = concat(header(3ull << 28, content_size), frame);
  const Parsed r = parse(payload);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "block list streams do not add up to content_size");
  EXPECT_LE(r.largest, 32768 * frame.size());
  EXPECT_LT(r.total, kBound);
}

// A valid zstd frame of a few bytes whose content is consistent with itself
// but not with its block_count: the block table is reserved from the bytes
// the streams have, not from block_count.
TEST(AllocationBound, AHugeBlockCountReservesOnlyWhatTheStreamsCanHold) {
  // Six streams: a structure stream that splits nothing and codes one
  // present root block, one disparity and one parallax residual.
  mm::bs::ByteWriter content;
  const std::vector<std::vector<std::uint8_t>> streams = {{0x40}, {}, {0x00}, {}, {}, {0x00}};
  for (const auto& s : streams) {
    content.leb128(s.size());
    content.bytes(s);
  }
  std::vector<std::uint8_t> packed(ZSTD_compressBound(content.size()));
  packed.resize(ZSTD_compress(packed.data(), packed.size(), content.data().data(), content.size(), 19));
  const auto payload = concat(header(3ull << 28, content.size()), packed);
  ASSERT_LT(payload.size(), 64u);
  const Parsed r = parse(payload);
  EXPECT_FALSE(r.ok);
  EXPECT_LT(r.largest, std::size_t(4096)) << r.error;
  EXPECT_LT(r.total, kBound);
}

}  // namespace
