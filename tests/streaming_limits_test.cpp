// The streaming API's resources: the caller's picture allocator (called once
// per picture, released once, after close too, its buffer's padding left
// alone, its failures and contract breaches reported), max_pixels refused on
// SEQH before any picture, max_frame_delay refused at the FRAM that exceeds
// it, frames that wait for a face's nodes, and tables that grow with the
// records that arrive, not with the header's counts.
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <set>

#include "mm/bitstream/stream.h"
#include "mm/encoder/keyframe_encoder.h"
#include "museum_stream.h"
#include "streaming_feed.h"

namespace {

using mm::testing::Bytes;
using mm::testing::Call;
using mm::testing::museum_stream;

constexpr std::ptrdiff_t kPad = 64;  // bytes past each row's pixels the library must leave alone
constexpr std::uint8_t kUntouched = 0xAB;

struct CountingAllocator {
  int allocs = 0, releases = 0;
  int fail_at = -1;       // this alloc returns ENOMEM
  bool misalign = false;  // hand out a buffer 1 byte off
  std::set<void*> live;   // allocator_data of the pictures not yet released
  std::ptrdiff_t stride(std::uint32_t width) const {
    return (std::ptrdiff_t(width) * 3 + 63) / 64 * 64 + kPad;
  }

  static int alloc(MmdecPicture* p, void* cookie) {
    auto& a = *static_cast<CountingAllocator*>(cookie);
    if (a.allocs++ == a.fail_at) return MMDEC_ERR(ENOMEM);
    EXPECT_EQ(p->data, nullptr);
    EXPECT_EQ(p->format, MMDEC_PIXEL_RGB24);
    const std::ptrdiff_t stride = a.stride(p->width);
    const std::size_t bytes = std::size_t(stride) * p->height;
    auto* base = static_cast<std::uint8_t*>(std::aligned_alloc(64, bytes + 64));
    std::memset(base, kUntouched, bytes + 64);
    p->data = base + (a.misalign ? 1 : 0);
    p->stride = stride;
    p->allocator_data = base;
    a.live.insert(base);
    return 0;
  }
  static void release(MmdecPicture* p, void* cookie) {
    auto& a = *static_cast<CountingAllocator*>(cookie);
    ++a.releases;
    EXPECT_EQ(a.live.erase(p->allocator_data), 1u) << "released twice, or not ours";
    std::free(p->allocator_data);
  }
  MmdecSettings settings() {
    MmdecSettings s = mm::testing::default_settings();
    s.allocator = {this, alloc, release};
    return s;
  }
};

// Every byte of the picture's buffer outside its pixels is as the
// allocator left it.
bool padding_untouched(const MmdecPicture& p) {
  for (std::uint32_t y = 0; y < p.height; ++y)
    for (std::ptrdiff_t x = std::ptrdiff_t(p.width) * 3; x < p.stride; ++x)
      if (p.data[std::ptrdiff_t(y) * p.stride + x] != kUntouched) return false;
  return true;
}

TEST(StreamingLimits, TheAllocatorIsCalledOncePerPictureAndReleasedOnceAlsoAfterClose) {
  const Bytes& b = museum_stream();
  const auto whole = mm::testing::decode_whole(b);
  CountingAllocator a;
  const MmdecSettings s = a.settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), b.size(), nullptr), 0);
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  std::vector<MmdecPicture> pics;
  for (;;) {
    MmdecPicture p;
    if (mmdec_get_picture(c, &p) != 0) break;
    pics.push_back(p);
  }
  MmdecPicture p;
  ASSERT_EQ(mmdec_decode_frame(c, 5, &p), 0);  // the 0.1.0 functions use it too
  pics.push_back(p);
  ASSERT_EQ(mmdec_synthesize(c, 0, 30000, &p), 0);
  pics.push_back(p);
  ASSERT_EQ(pics.size(), 19u);
  EXPECT_EQ(a.allocs, 19);
  MmdecPicture extra;
  ASSERT_EQ(mmdec_picture_ref(&extra, &pics[0]), 0);
  mmdec_close(&c);
  EXPECT_EQ(a.releases, 0);
  for (std::size_t i = 0; i < 17; ++i) {
    EXPECT_EQ(pics[i].stride, a.stride(96));
    EXPECT_TRUE(mm::testing::rows_of(pics[i]) == whole.pictures[i].rows) << i;
    EXPECT_TRUE(padding_untouched(pics[i])) << i;
    EXPECT_EQ(pics[i].allocator_data, static_cast<void*>(pics[i].data));
  }
  EXPECT_TRUE(mm::testing::rows_of(pics[17]) == whole.pictures[5].rows);
  for (MmdecPicture& pic : pics) mmdec_picture_unref(&pic);
  EXPECT_EQ(a.releases, 18);  // frame 0 is still referenced
  mmdec_picture_unref(&extra);
  EXPECT_EQ(a.releases, 19);
  EXPECT_TRUE(a.live.empty());
}

TEST(StreamingLimits, AnAllocatorFailureLeavesTheFrameNext) {
  const Bytes& b = museum_stream();
  CountingAllocator a;
  a.fail_at = 1;
  const MmdecSettings s = a.settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), b.size(), nullptr), 0);
  MmdecPicture p;
  ASSERT_EQ(mmdec_get_picture(c, &p), 0);
  EXPECT_EQ(p.frame_index, 0u);
  mmdec_picture_unref(&p);
  EXPECT_EQ(mmdec_get_picture(c, &p), MMDEC_ERR(ENOMEM));
  EXPECT_EQ(p.data, nullptr);
  EXPECT_STREQ(mmdec_last_error(c),
               "out of memory allocating a 96x64 picture (the picture allocator returned ENOMEM)");
  ASSERT_EQ(mmdec_get_picture(c, &p), 0);
  EXPECT_EQ(p.frame_index, 1u);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  EXPECT_EQ(a.allocs, 3);
  EXPECT_EQ(a.releases, 2);
}

// mmdec_decode_frame and mmdec_synthesize report the allocator's failure
// too, and the context goes on decoding; an error code other than ENOMEM
// is passed on with its own message.
TEST(StreamingLimits, AnAllocatorFailureInDecodeFrameAndSynthesizeHasAMessage) {
  const Bytes& b = museum_stream();
  CountingAllocator a;
  a.fail_at = 0;
  const MmdecSettings s = a.settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  MmdecPicture p;
  EXPECT_EQ(mmdec_decode_frame(c, 3, &p), MMDEC_ERR(ENOMEM));
  EXPECT_EQ(p.data, nullptr);
  EXPECT_STREQ(mmdec_last_error(c),
               "out of memory allocating a 96x64 picture (the picture allocator returned ENOMEM)");
  ASSERT_EQ(mmdec_decode_frame(c, 3, &p), 0);
  EXPECT_EQ(p.frame_index, 3u);
  mmdec_picture_unref(&p);
  a.fail_at = 2;
  EXPECT_EQ(mmdec_synthesize(c, 0, 32768, &p), MMDEC_ERR(ENOMEM));
  EXPECT_STREQ(mmdec_last_error(c),
               "out of memory allocating a 96x64 picture (the picture allocator returned ENOMEM)");
  mmdec_close(&c);
  EXPECT_EQ(a.allocs, 3);
  EXPECT_EQ(a.releases, 1);
  EXPECT_TRUE(a.live.empty());
}

TEST(StreamingLimits, AnAllocatorErrorOtherThanEnomemIsReturnedWithAMessage) {
  const Bytes& b = museum_stream();
  struct Refusing {
    static int alloc(MmdecPicture*, void*) { return MMDEC_ERR(EINVAL); }
    static void release(MmdecPicture*, void*) { ADD_FAILURE() << "nothing was allocated"; }
  };
  MmdecSettings s = mm::testing::default_settings();
  s.allocator = {nullptr, Refusing::alloc, Refusing::release};
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), b.size(), nullptr), 0);
  MmdecPicture p;
  EXPECT_EQ(mmdec_get_picture(c, &p), MMDEC_ERR(EINVAL));
  EXPECT_EQ(std::string(mmdec_last_error(c)), "the picture allocator failed for a 96x64 picture (returned " +
                                                  std::to_string(MMDEC_ERR(EINVAL)) + ")");
  mmdec_close(&c);
}

TEST(StreamingLimits, ABufferThatBreaksTheContractIsReleasedAndRefused) {
  const Bytes& b = museum_stream();
  CountingAllocator a;
  a.misalign = true;
  const MmdecSettings s = a.settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), b.size(), nullptr), 0);
  MmdecPicture p;
  EXPECT_EQ(mmdec_get_picture(c, &p), MMDEC_ERR(EINVAL));
  EXPECT_NE(std::string(mmdec_last_error(c)).find("contract"), std::string::npos) << mmdec_last_error(c);
  EXPECT_EQ(a.allocs, 1);
  EXPECT_EQ(a.releases, 1);
  mmdec_close(&c);
  // One callback without the other: settings the library cannot use.
  MmdecSettings half = mm::testing::default_settings();
  half.allocator.alloc_picture = CountingAllocator::alloc;
  EXPECT_EQ(mmdec_open_stream(&c, &half), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_open(&c, b.data(), b.size(), &half), MMDEC_ERR(EINVAL));
}

TEST(StreamingLimits, MaxPixelsRefusesTheStreamOnSeqhBeforeAnyPicture) {
  const Bytes& b = museum_stream();
  const auto seqh = mm::testing::find_chunk(b, "SEQH");
  CountingAllocator a;
  MmdecSettings s = a.settings();
  s.max_pixels = 96 * 64 - 1;
  const auto whole = mm::testing::decode_whole(b, s);
  ASSERT_TRUE(whole.open_failed);
  EXPECT_EQ(whole.error, "frame size 96x64 exceeds the configured pixel limit");
  const auto streamed = mm::testing::stream_in_pieces(
      b, [](std::size_t) { return std::size_t(1); }, s);
  EXPECT_EQ(streamed.failed, Call::send);
  EXPECT_EQ(streamed.error, whole.error);
  EXPECT_EQ(streamed.piece_ends.back(), seqh.end);  // the byte that completed SEQH
  EXPECT_TRUE(streamed.pictures.empty());
  EXPECT_EQ(a.allocs, 0);
  s.max_pixels = 96 * 64;
  EXPECT_EQ(mm::testing::stream_in_pieces(
                b, [](std::size_t) { return std::size_t(1000); }, s)
                .failed,
            Call::none);
}

mm::bs::Node node(std::uint32_t id, int seed) {
  mm::RgbImage img(8, 6);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = std::uint8_t(i * 5 + std::size_t(seed));
  mm::bs::Node n;
  n.node_id = id;
  const auto coded = mm::enc::encode_keyframe(img, {});
  n.keyframe_codec = coded.codec;
  n.payload = coded.payload;
  return n;
}

mm::bs::SequenceHeader header(std::uint32_t frames, std::uint32_t nodes, std::uint32_t faces) {
  mm::bs::SequenceHeader h;
  h.width = 8;
  h.height = 6;
  h.frame_count = frames;
  h.node_count = nodes;
  h.face_count = faces;
  return h;
}

TEST(StreamingLimits, MaxFrameDelayRefusesTheFramThatExceedsItEitherWay) {
  // Frames 2, 1, 0 of one keyframe, in that order: 2 frames wait for frame 0.
  mm::bs::StreamWriter w(header(3, 1, 0));
  w.node(node(0, 1));
  for (std::uint32_t f : {2u, 1u, 0u}) w.frame(mm::bs::node_frame(f, 0));
  const Bytes b = w.finish();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  EXPECT_EQ(mmdec_get_frame_delay(c), 2);
  mmdec_close(&c);
  const auto ok = mm::testing::stream_in_pieces(
      b, [](std::size_t) { return std::size_t(1); }, s);
  ASSERT_EQ(ok.failed, Call::none) << ok.error;
  ASSERT_EQ(ok.pictures.size(), 3u);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(ok.pictures[i].frame_index, i);
  s.max_frame_delay = 1;
  const auto frame1 = mm::testing::find_chunk(b, "FRAM", 1);
  const auto whole = mm::testing::decode_whole(b, s);
  ASSERT_TRUE(whole.open_failed);
  EXPECT_EQ(whole.error, "FRAM chunk at offset " + std::to_string(frame1.offset) +
                             " (frame 1): frame delay 2 exceeds the configured max_frame_delay 1");
  const auto refused = mm::testing::stream_in_pieces(
      b, [](std::size_t) { return std::size_t(3); }, s);
  EXPECT_EQ(refused.failed, Call::send);
  EXPECT_EQ(refused.error, whole.error);
  s.max_frame_delay = 2;
  EXPECT_FALSE(mm::testing::decode_whole(b, s).open_failed);
}

TEST(StreamingLimits, AFaceFrameWaitsForTheNodesOfItsFace) {
  // NODE 0, FACE 0 (nodes 0 and 1, no blocks), frame 0 of the face, and only
  // then NODE 1: the container allows it (spec.md 3.3), decoding needs both.
  mm::bs::StreamWriter w(header(2, 2, 1));
  w.node(node(0, 1));
  mm::bs::Face face;
  face.node_ids = {0, 1, 0};
  face.max_block_log2 = 3;
  w.face(face);
  w.frame(mm::bs::face_frame(0, 0, 32768));
  w.node(node(1, 2));
  w.frame(mm::bs::node_frame(1, 1));
  const Bytes b = w.finish();
  const auto whole = mm::testing::decode_whole(b);
  ASSERT_EQ(whole.error, "");
  const auto node1 = mm::testing::find_chunk(b, "NODE", 1);
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), node1.offset, nullptr), 0);
  MmdecPicture p;
  EXPECT_EQ(mmdec_get_picture(c, &p), MMDEC_ERR(EAGAIN));
  ASSERT_EQ(mmdec_send_data(c, b.data() + node1.offset, node1.end - node1.offset, nullptr), 0);
  ASSERT_EQ(mmdec_get_picture(c, &p), 0);
  EXPECT_EQ(p.frame_index, 0u);
  EXPECT_TRUE(mm::testing::rows_of(p) == whole.pictures[0].rows);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
  // Without NODE 1 at all, the frame is given at the end of the stream, with
  // mmdec_decode_frame's error.
  mm::bs::StreamWriter v(header(1, 2, 1));
  v.node(node(0, 1));
  v.face(face);
  v.frame(mm::bs::face_frame(0, 0, 32768));
  const Bytes missing = v.finish();
  const auto streamed = mm::testing::stream_in_pieces(missing, [](std::size_t) { return std::size_t(9); });
  EXPECT_EQ(streamed.failed, Call::get);
  EXPECT_EQ(streamed.error, mm::testing::decode_whole(missing).error);
  EXPECT_NE(streamed.error.find("names node 1, which is not in the stream"), std::string::npos)
      << streamed.error;
}

TEST(StreamingLimits, TablesGrowWithTheRecordsThatArriveNotWithTheHeadersCounts) {
  // A header claiming the largest counts, a node and a frame with the largest
  // ids: mmdec_open refuses it by size at once; a streaming context takes it
  // with memory for two records.
  mm::bs::StreamWriter w(header(mm::bs::kMaxFrames, mm::bs::kMaxNodes, mm::bs::kMaxFaces));
  w.node(node(mm::bs::kMaxNodes - 1, 1));
  w.frame(mm::bs::node_frame(mm::bs::kMaxFrames - 1, mm::bs::kMaxNodes - 1));
  const Bytes b = w.finish();
  EXPECT_EQ(
      mm::testing::decode_whole(b).error.rfind("stream is truncated or SEQH is wrong: 16777216 frames", 0),
      0u);
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  const std::size_t before = mallinfo2().uordblks;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(mmdec_send_data(c, b.data(), b.size(), nullptr), 0);
  const std::size_t used = mallinfo2().uordblks - before;
  EXPECT_LT(used, std::size_t(1) << 20) << used << " bytes";
  MmdecFrameInfo fi;
  EXPECT_EQ(mmdec_get_frame_info(c, mm::bs::kMaxFrames - 1, &fi), 0);
  EXPECT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), MMDEC_ERR(EBADMSG));
  EXPECT_STREQ(mmdec_last_error(c), "frame 0 has no frame record");
  mmdec_close(&c);
}

}  // namespace
