// Coded frame params (spec.md 4.10): the prediction, the writer's choice
// between coded and raw records, and what a decoder's scan reads back.
#include "mm/bitstream/frame_params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "mm/bitstream/stream.h"

namespace {

using mm::bs::FaceParamState;
using mm::bs::ProjectiveParams;

ProjectiveParams shifted(double tx, double ty, std::int64_t ex) {
  ProjectiveParams p = mm::bs::identity_projective();
  p.m[2] = std::llround(tx * double(std::int64_t(1) << mm::bs::kProjectiveFracBits));
  p.m[5] = std::llround(ty * double(std::int64_t(1) << mm::bs::kProjectiveFracBits));
  p.e[0] = ex;
  return p;
}

mm::bs::Face planar_face() {
  mm::bs::Face f;
  f.motion_model = mm::bs::kMotionModelPlanar;
  f.max_block_log2 = 0;
  f.node_ids = {0, 1, 0};
  f.endpoints[0][0] = f.endpoints[1][1] = mm::bs::identity_projective();
  f.endpoints[0][1] = shifted(-3, 1, 1 << 20);
  f.endpoints[1][0] = shifted(3, -1, -(1 << 20));
  return f;
}

// The params of view k of 9 on a path that bends away from the endpoints'
// line.
std::vector<ProjectiveParams> path_params(int k) {
  const double t = k / 8.0, bend = 0.8 * t * (1 - t);
  return {shifted(-3 * t + bend, t, std::llround((1 << 20) * t)),
          shifted(3 * (1 - t) + bend, -(1 - t), -std::llround((1 << 20) * (1 - t)))};
}

// Two 4x4 nodes with one plane each, a planar face and views 1..7, whose
// records are made by `make` from the exact params of each.
std::vector<std::uint8_t> arc_stream(const std::function<void(mm::bs::FrameRecord&, FaceParamState&)>& make) {
  mm::bs::SequenceHeader h;
  h.width = h.height = 4;
  h.frame_count = 9;
  h.node_count = 2;
  h.face_count = 1;
  mm::bs::StreamWriter w(h);
  for (std::uint32_t i = 0; i < 2; ++i) {
    mm::bs::Node n;
    n.node_id = i;
    n.payload = {1, 2, 3};
    w.node(n);
    mm::bs::NodeGeometry g;
    g.node_id = i;
    g.max_block_log2 = 2;
    mm::bs::Block b;
    b.size_log2 = 2;
    b.disparity = b.parallax = std::uint16_t(1000 + i);
    g.blocks = {b};
    w.geometry(g);
  }
  const mm::bs::Face face = planar_face();
  w.face(face);
  FaceParamState mirror = mm::bs::face_param_state(face);
  w.frame(mm::bs::node_frame(0, 0));
  for (int k = 1; k < 8; ++k) {
    mm::bs::FrameRecord r = mm::bs::face_frame(std::uint32_t(k), 0, std::uint32_t(k * 8192), path_params(k));
    make(r, mirror);
    w.frame(r);
  }
  w.frame(mm::bs::node_frame(8, 1));
  return w.finish();
}

mm::bs::StreamMap scan(const std::vector<std::uint8_t>& bytes) {
  mm::bs::StreamMap map;
  std::string error;
  EXPECT_TRUE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) << error;
  return map;
}

bool same(const ProjectiveParams& a, const ProjectiveParams& b) {
  return mm::bs::param_coefficients(a) == mm::bs::param_coefficients(b);
}

TEST(FrameParams, PredictionIsTheBlendPlusTheExtrapolatedDeviation) {
  FaceParamState s = mm::bs::face_param_state(planar_face());
  ASSERT_TRUE(s.usable);
  ProjectiveParams p[3];
  // No history: the endpoints' blend, floored (m[2] of source 0 at t = 1/4
  // is -3/4 of 2^28, e[0] 1/4 of 2^20).
  mm::bs::predict_frame_params(s, 16384, 0, p);
  EXPECT_EQ(p[0].m[2], -(std::int64_t(3) << 26));
  EXPECT_EQ(p[0].e[0], 1 << 18);
  // Deviations of +40 then +100 in m[2]: the next is predicted +160.
  ProjectiveParams v[2] = {p[0], p[1]};
  v[0].m[2] += 40;
  mm::bs::record_frame_params(s, 16384, 0, v);
  mm::bs::predict_frame_params(s, 16384, 0, p);
  EXPECT_EQ(p[0].m[2], v[0].m[2]);  // one frame: its deviation
  v[0].m[2] += 60;
  mm::bs::record_frame_params(s, 16384, 0, v);
  mm::bs::predict_frame_params(s, 16384, 0, p);
  EXPECT_EQ(p[0].m[2], -(std::int64_t(3) << 26) + 160);
  EXPECT_EQ(s.history, 2);
}

TEST(FrameParams, CodedRecordsScanBackToWhatTheWriterWasGiven) {
  std::vector<std::vector<ProjectiveParams>> written;
  const auto bytes = arc_stream([&](mm::bs::FrameRecord& r, FaceParamState& mirror) {
    r.params_coded = true;
    r.param_shifts = {2, 10, 0};
    ASSERT_TRUE(mm::bs::quantise_frame_params(mirror, r.t, 0, r.projective.data(), r.param_shifts,
                                              r.projective.data()));
    mm::bs::record_frame_params(mirror, r.t, 0, r.projective.data());
    written.push_back(r.projective);
  });
  EXPECT_EQ(bytes[8], mm::bs::kVersionMajorGeometry);
  EXPECT_EQ(bytes[9], mm::bs::kVersionMinorCodedParams);
  const mm::bs::StreamMap map = scan(bytes);
  for (int k = 1; k < 8; ++k) {
    const mm::bs::FrameRecord& f = map.frames[std::size_t(k)];
    EXPECT_TRUE(f.params_coded) << k;
    EXPECT_EQ(f.param_shifts, (std::array<std::uint8_t, 3>{2, 10, 0}));
    ASSERT_EQ(f.projective.size(), 2u);
    for (int s = 0; s < 2; ++s)
      EXPECT_TRUE(same(f.projective[std::size_t(s)], written[std::size_t(k - 1)][std::size_t(s)]));
  }
}

TEST(FrameParams, QuantisingMovesEachCoefficientByAtMostHalfAStep) {
  FaceParamState s = mm::bs::face_param_state(planar_face());
  for (int k = 1; k < 8; ++k) {
    const std::vector<ProjectiveParams> exact = path_params(k);
    ProjectiveParams coded[3];
    ASSERT_TRUE(
        mm::bs::quantise_frame_params(s, std::uint32_t(k * 8192), 0, exact.data(), {6, 12, 3}, coded));
    for (int src = 0; src < 2; ++src) {
      const auto x = mm::bs::param_coefficients(exact[std::size_t(src)]),
                 c = mm::bs::param_coefficients(coded[src]);
      for (int i = 0; i < mm::bs::kParamCoefficients; ++i) {
        const std::int64_t half =
            (std::int64_t(1) << (std::array<int, 3>{6, 12, 3}[std::size_t(mm::bs::param_class(i))])) / 2;
        EXPECT_LE(std::abs(c[std::size_t(i)] - x[std::size_t(i)]), half) << k << " " << src << " " << i;
      }
    }
    mm::bs::record_frame_params(s, std::uint32_t(k * 8192), 0, coded);
  }
}

TEST(FrameParams, ParamsOffTheirStepsAreWrittenRawAndExact) {
  const auto bytes = arc_stream([](mm::bs::FrameRecord& r, FaceParamState&) {
    r.params_coded = true;
    r.param_shifts = {20, 20, 20};
    r.projective[0].m[0] += r.frame_index * r.frame_index;  // off these steps whatever the prediction
  });
  const mm::bs::StreamMap map = scan(bytes);
  EXPECT_EQ(bytes[9], 0);  // no coded record: 2.0
  for (int k = 1; k < 8; ++k) {
    EXPECT_FALSE(map.frames[std::size_t(k)].params_coded);
    EXPECT_EQ(map.frames[std::size_t(k)].projective[0].m[0], path_params(k)[0].m[0] + k * k);
    for (int s = 1; s < 2; ++s)
      EXPECT_TRUE(
          same(map.frames[std::size_t(k)].projective[std::size_t(s)], path_params(k)[std::size_t(s)]));
  }
}

TEST(FrameParams, RawRecordsFeedTheHistoryOfCodedOnes) {
  // Odd views raw, even ones coded against a history that holds the raw.
  const auto bytes = arc_stream([](mm::bs::FrameRecord& r, FaceParamState& mirror) {
    if (r.frame_index % 2 == 0) {
      r.params_coded = true;
      r.param_shifts = {0, 0, 0};
    }
    mm::bs::record_frame_params(mirror, r.t, 0, r.projective.data());
  });
  const mm::bs::StreamMap map = scan(bytes);
  for (int k = 1; k < 8; ++k) {
    EXPECT_EQ(map.frames[std::size_t(k)].params_coded, k % 2 == 0);
    for (int s = 0; s < 2; ++s)
      EXPECT_TRUE(
          same(map.frames[std::size_t(k)].projective[std::size_t(s)], path_params(k)[std::size_t(s)]));
  }
}

TEST(FrameParams, EveryTruncationOfACodedStreamIsRejected) {
  const auto bytes = arc_stream([](mm::bs::FrameRecord& r, FaceParamState& mirror) {
    r.params_coded = true;
    mm::bs::record_frame_params(mirror, r.t, 0, r.projective.data());
  });
  for (std::size_t n = 0; n < bytes.size(); n += 7) {
    mm::bs::StreamMap map;
    std::string error;
    EXPECT_FALSE(mm::bs::scan_stream(bytes.data(), n, map, error)) << n;
  }
}

}  // namespace
