// The streaming C API (mmdec_open_stream, mmdec_send_data, mmdec_get_picture):
// a stream sent in pieces of any size gives exactly the pictures of
// mmdec_decode_frame, in frame_index order, each with the props of the piece
// that completed its FRAM chunk; pictures wait for the chunks they need;
// EAGAIN both ways; errors and truncations are reported by the call that
// sees them, with mmdec_open's message, and stay; flush and seek; pictures
// outlive the context.
#include <gtest/gtest.h>

#include <random>

#include "chunk_places.h"
#include "mm/bitstream/stream.h"
#include "museum_stream.h"
#include "streaming_feed.h"

namespace {

using mm::testing::Bytes;
using mm::testing::Call;
using mm::testing::museum_stream;

const mm::testing::Whole& museum_whole() {
  static const mm::testing::Whole w = mm::testing::decode_whole(museum_stream());
  return w;
}

// The pictures of the whole stream, frame i first, as streaming must give them.
void expect_frames_from(const std::vector<mm::testing::OutPicture>& got, std::uint32_t first,
                        const std::string& what) {
  const auto& whole = museum_whole().pictures;
  ASSERT_EQ(got.size(), whole.size() - first) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].frame_index, first + i) << what;
    EXPECT_TRUE(got[i].rows == whole[first + i].rows) << what << ": frame " << first + i;
  }
}

// Sends bytes [from, to) of `b` in one piece.
int send(MmdecContext* c, const Bytes& b, std::size_t from, std::size_t to) {
  return mmdec_send_data(c, b.data() + from, to - from, nullptr);
}

std::uint32_t next_frame(MmdecContext* c, int* code = nullptr) {
  MmdecPicture p;
  const int r = mmdec_get_picture(c, &p);
  if (code) *code = r;
  const std::uint32_t f = r == 0 ? p.frame_index : UINT32_MAX;
  mmdec_picture_unref(&p);
  return f;
}

TEST(StreamingApi, PiecesOfAnySizeGiveTheFramesOfDecodeFrameInOrderWithTheirProps) {
  const Bytes& bytes = museum_stream();
  ASSERT_FALSE(museum_whole().open_failed) << museum_whole().error;
  ASSERT_EQ(museum_whole().error, "");
  ASSERT_EQ(museum_whole().pictures.size(), 17u);
  std::mt19937 rng(7);
  std::vector<std::pair<std::string, mm::testing::PieceSizes>> ways = {
      {"1 byte", [](std::size_t) { return std::size_t(1); }},
      {"7 bytes", [](std::size_t) { return std::size_t(7); }},
      {"random", [&](std::size_t) { return std::size_t(rng() % 600 + 1); }},
      {"whole", [&](std::size_t) { return bytes.size(); }},
  };
  for (const auto& [what, sizes] : ways) {
    const mm::testing::Streamed s = mm::testing::stream_in_pieces(bytes, sizes);
    EXPECT_EQ(s.failed, Call::none) << what << ": " << s.error;
    expect_frames_from(s.pictures, 0, what);
    const auto pieces = mm::testing::fram_pieces(bytes, s.piece_ends);
    for (const auto& p : s.pictures) {
      EXPECT_EQ(p.timestamp, mm::testing::piece_timestamp(pieces[p.frame_index])) << what;
      EXPECT_EQ(p.user_data, mm::testing::piece_tag(pieces[p.frame_index])) << what;
    }
  }
}

TEST(StreamingApi, NothingComesBeforeItsChunksAndInfoWaitsForSeqh) {
  const Bytes& b = museum_stream();
  const auto seqh = mm::testing::find_chunk(b, "SEQH");
  const auto fram0 = mm::testing::find_chunk(b, "FRAM", 0);
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  MmdecStreamInfo info;
  int code = 0;
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(EAGAIN));
  EXPECT_EQ(mmdec_get_info(c, &info), MMDEC_ERR(EAGAIN));
  EXPECT_EQ(mmdec_get_frame_delay(c), MMDEC_ERR(EAGAIN));
  ASSERT_EQ(send(c, b, 0, seqh.end - 1), 0);
  EXPECT_EQ(mmdec_get_info(c, &info), MMDEC_ERR(EAGAIN));
  ASSERT_EQ(send(c, b, seqh.end - 1, fram0.end - 1), 0);
  ASSERT_EQ(mmdec_get_info(c, &info), 0);
  EXPECT_EQ(info.frame_count, 17u);
  EXPECT_EQ(info.width, 96u);
  EXPECT_EQ(mmdec_get_frame_delay(c), 17);  // a bound only: records may come in any order
  MmdecFrameInfo fi;
  EXPECT_EQ(mmdec_get_frame_info(c, 0, &fi), MMDEC_ERR(EAGAIN));
  EXPECT_EQ(mmdec_get_frame_info(c, 17, &fi), MMDEC_ERR(EINVAL));
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(EAGAIN));  // one byte of FRAM 0 is missing
  MmdecDataProps props = {};
  props.timestamp = 42;
  ASSERT_EQ(mmdec_send_data(c, b.data() + fram0.end - 1, 1, &props), 0);
  EXPECT_EQ(mmdec_get_frame_info(c, 0, &fi), 0);
  MmdecPicture p;
  ASSERT_EQ(mmdec_get_picture(c, &p), 0);
  EXPECT_EQ(p.frame_index, 0u);
  EXPECT_EQ(p.timestamp, 42);
  EXPECT_TRUE(mm::testing::rows_of(p) == museum_whole().pictures[0].rows);
  mmdec_picture_unref(&p);
  mmdec_close(&c);
}

TEST(StreamingApi, AKeyframeWaitsForTheInBetweensBeforeItAndDecodesByIndexMeanwhile) {
  const Bytes& b = museum_stream();
  // The reference order: NODE 0, FRAM 0, NODE 1, FRAM of node 1, FACE 0,
  // FRAMs 1 .. k1 - 1, ...
  const auto node1 = mm::testing::find_chunk(b, "NODE", 1);
  const auto places = mm::testing::chunk_places(b);
  std::size_t key_fram = 0;
  for (std::size_t i = 0; i < places.size(); ++i)
    if (places[i].offset == node1.offset) key_fram = i + 1;
  ASSERT_EQ(places[key_fram].type, "FRAM");
  const std::uint32_t k1 = places[key_fram].id;
  ASSERT_GT(k1, 1u);
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, places[key_fram].end), 0);
  EXPECT_EQ(next_frame(c), 0u);
  int code = 0;
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(EAGAIN));  // frame 1 needs FACE 0
  MmdecPicture p;
  ASSERT_EQ(mmdec_decode_frame(c, k1, &p), 0);  // random access to what has arrived
  EXPECT_TRUE(mm::testing::rows_of(p) == museum_whole().pictures[k1].rows);
  mmdec_picture_unref(&p);
  EXPECT_EQ(mmdec_decode_frame(c, 1, &p), MMDEC_ERR(EAGAIN));
  EXPECT_EQ(mmdec_synthesize(c, 0, 100, &p), MMDEC_ERR(EAGAIN));
  ASSERT_EQ(send(c, b, places[key_fram].end, b.size()), 0);
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  for (std::uint32_t i = 1; i < 17; ++i) EXPECT_EQ(next_frame(c), i);
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(ENODATA));
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(ENODATA));
  EXPECT_EQ(mmdec_send_data(c, b.data(), 1, nullptr), MMDEC_ERR(EINVAL));  // after the end
  EXPECT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);                   // ending again is harmless
  mmdec_close(&c);
}

TEST(StreamingApi, SendRefusesWhileAPictureIsReadyAndTakesNothing) {
  const Bytes& b = museum_stream();
  const auto fram0 = mm::testing::find_chunk(b, "FRAM", 0);
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, fram0.end), 0);
  EXPECT_EQ(send(c, b, fram0.end, b.size()), MMDEC_ERR(EAGAIN));
  EXPECT_EQ(next_frame(c), 0u);
  ASSERT_EQ(send(c, b, fram0.end, b.size()), 0);  // the same piece again: nothing of it was taken
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  for (std::uint32_t i = 1; i < 17; ++i) EXPECT_EQ(next_frame(c), i);
  mmdec_close(&c);
}

TEST(StreamingApi, TruncatedStreamsReportAtTheEndWithMmdecOpensMessage) {
  const Bytes& b = museum_stream();
  const auto face0 = mm::testing::find_chunk(b, "FACE", 0);
  const auto indx = mm::testing::find_chunk(b, "INDX");
  // Inside a payload, inside the 12 framing bytes, at a chunk boundary.
  for (const std::size_t cut : {face0.offset + 40, face0.offset + 5, indx.offset, b.size() - 1}) {
    const Bytes part(b.begin(), b.begin() + std::ptrdiff_t(cut));
    const mm::testing::Whole whole = mm::testing::decode_whole(part);
    ASSERT_TRUE(whole.open_failed);
    for (const std::size_t piece : {std::size_t(1), std::size_t(7), part.size()}) {
      const auto s = mm::testing::stream_in_pieces(part, [&](std::size_t) { return piece; });
      EXPECT_EQ(s.failed, Call::drain) << cut;
      EXPECT_EQ(s.code, MMDEC_ERR(EBADMSG)) << cut;
      EXPECT_EQ(s.error, whole.error) << cut << " in pieces of " << piece;
      // What had arrived comes out: the frames of the whole stream, in order.
      ASSERT_LE(s.pictures.size(), museum_whole().pictures.size());
      ASSERT_GE(s.pictures.size(), 1u) << cut << " in pieces of " << piece << ": " << s.error;
      for (std::size_t i = 0; i < s.pictures.size(); ++i) {
        EXPECT_EQ(s.pictures[i].frame_index, i);
        EXPECT_TRUE(s.pictures[i].rows == museum_whole().pictures[i].rows) << cut << ": frame " << i;
      }
    }
  }
  EXPECT_EQ(mm::testing::decode_whole(Bytes(b.begin(), b.begin() + std::ptrdiff_t(indx.offset))).error,
            "stream is truncated: it does not end with a SEND chunk");
  // The one difference: mmdec_open rejects a SEQH whose frames cannot fit in
  // the stream's size before anything else; streaming cannot know the size.
  const Bytes head(b.begin(), b.begin() + 200);
  EXPECT_EQ(mm::testing::decode_whole(head).error,
            "stream is truncated or SEQH is wrong: 17 frames cannot fit in 200 bytes");
  const auto s = mm::testing::stream_in_pieces(head, [](std::size_t) { return std::size_t(7); });
  EXPECT_EQ(s.failed, Call::drain);
  EXPECT_EQ(s.error.rfind("stream is truncated inside the ", 0), 0u) << s.error;
}

TEST(StreamingApi, InvalidDataFailsTheSendThatCompletesItAndTheContextStaysFailed) {
  Bytes b = museum_stream();
  const auto face0 = mm::testing::find_chunk(b, "FACE", 0);
  b[face0.offset + 20] ^= 0x10;  // CRC mismatch
  const mm::testing::Whole whole = mm::testing::decode_whole(b);
  ASSERT_TRUE(whole.open_failed);
  ASSERT_EQ(whole.error, "FACE chunk at offset " + std::to_string(face0.offset) +
                             ": checksum mismatch (the chunk is damaged)");
  std::vector<std::pair<int, std::string>> logged;
  MmdecSettings s = mm::testing::default_settings();
  s.logger_cookie = &logged;
  s.logger = [](void* cookie, int level, const char* msg) {
    static_cast<std::vector<std::pair<int, std::string>>*>(cookie)->emplace_back(level, msg);
  };
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, face0.end - 1), 0);
  EXPECT_EQ(next_frame(c), 0u);
  EXPECT_EQ(send(c, b, face0.end - 1, face0.end), MMDEC_ERR(EBADMSG));  // the byte completing FACE 0
  EXPECT_EQ(mmdec_last_error(c), whole.error);
  EXPECT_EQ(send(c, b, face0.end, b.size()), MMDEC_ERR(EBADMSG));
  EXPECT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), MMDEC_ERR(EBADMSG));
  EXPECT_EQ(mmdec_last_error(c), whole.error);
  int code = 0;
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(EBADMSG));
  // Logged once, as mmdec_last_error() has it; the repeats add nothing.
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0].first, MMDEC_LOG_ERROR);
  EXPECT_EQ(logged[0].second, whole.error);
  mmdec_close(&c);
  // mmdec_open logs its failure too.
  logged.clear();
  ASSERT_LT(mmdec_open(&c, b.data(), b.size(), &s), 0);
  mmdec_close(&c);
  ASSERT_EQ(logged.size(), 1u);
  EXPECT_EQ(logged[0].second, whole.error);
}

TEST(StreamingApi, FlushRestartsTheStream) {
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, b.size() / 2), 0);
  EXPECT_EQ(next_frame(c), 0u);
  EXPECT_EQ(next_frame(c), 1u);
  ASSERT_EQ(mmdec_flush(c), 0);
  MmdecStreamInfo info;
  EXPECT_EQ(mmdec_get_info(c, &info), MMDEC_ERR(EAGAIN));  // SEQH forgotten too
  ASSERT_EQ(send(c, b, 0, b.size()), 0);
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  std::vector<mm::testing::OutPicture> got;
  for (;;) {
    MmdecPicture p;
    if (mmdec_get_picture(c, &p) != 0) break;
    got.push_back({p.frame_index, mm::testing::rows_of(p), 0, nullptr});
    mmdec_picture_unref(&p);
  }
  expect_frames_from(got, 0, "after flush");
  mmdec_close(&c);
}

TEST(StreamingApi, SeekResumesAtANodeAndRecoversFromAnError) {
  const Bytes& b = museum_stream();
  mm::bs::StreamMap map;
  std::string error;
  ASSERT_TRUE(mm::bs::scan_stream(b.data(), b.size(), map, error)) << error;
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  EXPECT_EQ(mmdec_seek(c, 100), MMDEC_ERR(EINVAL));  // no SEQH yet
  Bytes damaged = b;
  damaged[map.nodes[0].offset + 30] ^= 1;
  EXPECT_EQ(send(c, damaged, 0, damaged.size()), MMDEC_ERR(EBADMSG));
  EXPECT_EQ(mmdec_seek(c, 20), MMDEC_ERR(EINVAL));  // inside SEQH
  for (std::uint32_t node = 0; node < 3; ++node) {
    mm::bs::Node n;
    ASSERT_TRUE(mm::bs::read_node(map.nodes[node], n, error)) << error;
    ASSERT_EQ(mmdec_seek(c, map.nodes[node].offset), 0);
    ASSERT_EQ(send(c, b, map.nodes[node].offset, b.size()), 0);
    ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0) << mmdec_last_error(c);
    std::vector<mm::testing::OutPicture> got;
    for (;;) {
      MmdecPicture p;
      if (mmdec_get_picture(c, &p) != 0) break;
      got.push_back({p.frame_index, mm::testing::rows_of(p), 0, nullptr});
      mmdec_picture_unref(&p);
    }
    // Output resumes at the node's own frame: the first FRAM after it.
    expect_frames_from(got, n.frame_index, "seek to node " + std::to_string(node));
    EXPECT_EQ(mmdec_get_frame_delay(c), 17);  // not seen whole: the bound
  }
  // A seek into the middle of an arc: the FRAMs there name a FACE that was
  // not sent again, which the stream refuses.
  const auto face0 = mm::testing::find_chunk(b, "FACE", 0);
  ASSERT_EQ(mmdec_seek(c, face0.end), 0);
  EXPECT_EQ(send(c, b, face0.end, b.size()), MMDEC_ERR(EBADMSG));
  EXPECT_NE(std::string(mmdec_last_error(c)).find("names face 0, which has not been sent"), std::string::npos)
      << mmdec_last_error(c);
  mmdec_close(&c);
  // An mmdec_open context: random access instead.
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  EXPECT_EQ(mmdec_seek(c, map.nodes[1].offset), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_flush(c), 0);
  mmdec_close(&c);
}

TEST(StreamingApi, FrameDelayOfTheReferenceEncodersStreamsIsOne) {
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  EXPECT_EQ(mmdec_get_frame_delay(c), 1);
  mmdec_close(&c);
  s.max_frame_delay = 3;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, 100), 0);
  EXPECT_EQ(mmdec_get_frame_delay(c), 3);  // the setting bounds it
  ASSERT_EQ(send(c, b, 100, b.size()), 0);
  EXPECT_EQ(mmdec_get_frame_delay(c), 3);
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  EXPECT_EQ(mmdec_get_frame_delay(c), 1);  // seen whole
  mmdec_close(&c);
  s.max_frame_delay = 1;  // enough
  EXPECT_EQ(mm::testing::stream_in_pieces(
                b, [](std::size_t) { return std::size_t(3); }, s)
                .failed,
            Call::none);
}

TEST(StreamingApi, PicturesOutliveTheContextAndAreReferenceCounted) {
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open_stream(&c, &s), 0);
  ASSERT_EQ(send(c, b, 0, b.size()), 0);
  ASSERT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), 0);
  MmdecPicture p[3], extra;
  for (auto& pic : p) ASSERT_EQ(mmdec_get_picture(c, &pic), 0);
  ASSERT_EQ(mmdec_picture_ref(&extra, &p[1]), 0);
  EXPECT_EQ(extra.data, p[1].data);
  EXPECT_EQ(extra.frame_index, 1u);
  mmdec_close(&c);
  for (int i = 0; i < 3; ++i)
    EXPECT_TRUE(mm::testing::rows_of(p[i]) == museum_whole().pictures[std::size_t(i)].rows) << i;
  mmdec_picture_unref(&p[1]);
  EXPECT_EQ(p[1].data, nullptr);
  EXPECT_TRUE(mm::testing::rows_of(extra) == museum_whole().pictures[1].rows);  // still referenced
  mmdec_picture_unref(&extra);
  mmdec_picture_unref(&p[0]);
  mmdec_picture_unref(&p[2]);
  MmdecPicture empty = {};
  EXPECT_EQ(mmdec_picture_ref(&extra, &empty), MMDEC_ERR(EINVAL));
}

// A released picture's buffer serves the next picture (no allocation per
// frame in steady state), but never one that is still held: held pictures
// keep their pixels while later frames are decoded, before and after close.
TEST(StreamingApi, ReleasedBuffersAreReusedAndHeldOnesNever) {
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  const auto& whole = museum_whole().pictures;
  MmdecPicture first;
  ASSERT_EQ(mmdec_decode_frame(c, 1, &first), 0);
  const std::uint8_t* reused = first.data;
  mmdec_picture_unref(&first);
  std::vector<MmdecPicture> held(6);
  for (std::uint32_t i = 0; i < held.size(); ++i) {
    ASSERT_EQ(mmdec_decode_frame(c, i + 2, &held[i]), 0);
    if (i == 0) {
      EXPECT_EQ(held[i].data, reused) << "the released buffer serves the next picture";
    }
    for (std::uint32_t j = 0; j < i; ++j) EXPECT_NE(held[i].data, held[j].data) << i << " and " << j;
  }
  for (std::uint32_t i = 0; i < held.size(); ++i)
    EXPECT_TRUE(mm::testing::rows_of(held[i]) == whole[i + 2].rows) << "held frame " << i + 2;
  // Released in any order, then served again: still the right pixels.
  for (std::size_t i = 0; i < held.size(); i += 2) mmdec_picture_unref(&held[i]);
  for (std::uint32_t i = 0; i < 3; ++i) {
    ASSERT_EQ(mmdec_decode_frame(c, 10 + i, &held[2 * i]), 0);
    EXPECT_TRUE(mm::testing::rows_of(held[2 * i]) == whole[10 + i].rows) << "frame " << 10 + i;
  }
  mmdec_close(&c);
  for (std::size_t i = 1; i < held.size(); i += 2)
    EXPECT_TRUE(mm::testing::rows_of(held[i]) == whole[i + 2].rows)
        << "held frame " << i + 2 << " after close";
  for (auto& p : held) mmdec_picture_unref(&p);  // after close: the pool outlives the context
}

TEST(StreamingApi, MmdecOpenContextsGivePicturesInOrderTooAndTakeNoData) {
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  for (std::uint32_t i = 0; i < 17; ++i) EXPECT_EQ(next_frame(c), i);
  int code = 0;
  EXPECT_EQ(next_frame(c, &code), UINT32_MAX);
  EXPECT_EQ(code, MMDEC_ERR(ENODATA));
  EXPECT_EQ(mmdec_send_data(c, b.data(), 10, nullptr), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_send_data(c, nullptr, 0, nullptr), MMDEC_ERR(EINVAL));
  mmdec_close(&c);
}

// Programs built against 0.1.0 have an MmdecPicture that ends at `ref`: the
// functions of that version must not write past it.
TEST(StreamingApi, TheFunctionsOf010WriteOnlyTheirPartOfThePicture) {
  static_assert(offsetof(MmdecPicture, timestamp) == offsetof(MmdecPicture, ref) + sizeof(void*));
  static_assert(sizeof(MmdecSettings) == offsetof(MmdecSettings, allocator) + 56);
  const Bytes& b = museum_stream();
  MmdecSettings s = mm::testing::default_settings();
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, b.data(), b.size(), &s), 0);
  auto tail_untouched = [](const MmdecPicture& p) {
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(&p);
    for (std::size_t i = offsetof(MmdecPicture, timestamp); i < sizeof p; ++i)
      if (bytes[i] != 0xCD) return false;
    return true;
  };
  MmdecPicture p;
  std::memset(&p, 0xCD, sizeof p);
  ASSERT_EQ(mmdec_decode_frame(c, 3, &p), 0);
  EXPECT_TRUE(tail_untouched(p));
  mmdec_picture_unref(&p);
  EXPECT_TRUE(tail_untouched(p));
  EXPECT_EQ(p.data, nullptr);
  ASSERT_EQ(mmdec_synthesize(c, 0, 1000, &p), 0);
  EXPECT_TRUE(tail_untouched(p));
  mmdec_picture_unref(&p);
  mmdec_close(&c);
}

}  // namespace
