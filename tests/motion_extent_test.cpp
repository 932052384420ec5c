// mmdec_motion_extent on conformance streams: zero for a still camera and
// an empty interval, symmetric, never more than the sum of its parts, and on
// linear trajectories the largest block offset the block lists carry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/stream.h"
#include "mmdec/mmdec.h"
#include "test_files.h"

namespace {

namespace fs = std::filesystem;
const fs::path kStreams = fs::path(MM_CONFORMANCE_DIR) / "streams";

std::vector<std::uint8_t> read_stream(const std::string& name) {
  return mm::testing::read_bytes(kStreams / (name + ".mmv"));
}

struct Opened {
  explicit Opened(const std::vector<std::uint8_t>& bytes) {
    MmdecSettings s;
    mmdec_default_settings(&s);
    rc = mmdec_open(&ctx, bytes.data(), bytes.size(), &s);
  }
  ~Opened() { mmdec_close(&ctx); }
  double extent(std::uint32_t face, std::uint32_t t0, std::uint32_t t1) {
    double px = -1;
    EXPECT_EQ(mmdec_motion_extent(ctx, face, t0, t1, &px), 0) << mmdec_last_error(ctx);
    return px;
  }
  MmdecContext* ctx = nullptr;
  int rc = 0;
};

TEST(MotionExtent, StillCameraAndEmptyIntervalsGiveZero) {
  Opened still(read_stream("still_copy"));
  ASSERT_EQ(still.rc, 0);
  EXPECT_EQ(still.extent(0, 0, 65536), 0.0);
  Opened slide(read_stream("lossless_slide_linear"));
  ASSERT_EQ(slide.rc, 0);
  EXPECT_EQ(slide.extent(0, 30000, 30000), 0.0);
}

TEST(MotionExtent, SymmetricAndSubadditive) {
  for (const char* name : {"lossless_slide_linear", "av1_orbit_quadratic", "projective_walk"}) {
    Opened o(read_stream(name));
    ASSERT_EQ(o.rc, 0) << name;
    MmdecStreamInfo info;
    ASSERT_EQ(mmdec_get_info(o.ctx, &info), 0);
    for (std::uint32_t f = 0; f < info.face_count; ++f) {
      const double whole = o.extent(f, 0, 65536);
      EXPECT_GT(whole, 0) << name << " face " << f;
      EXPECT_NEAR(whole, o.extent(f, 65536, 0), 1e-9) << name << " face " << f;
      // A chord is never longer than the path it cuts short, but each of
      // the four segments may gain up to one 1/16 px rounding diagonal.
      EXPECT_LE(whole, o.extent(f, 0, 20000) + o.extent(f, 20000, 65536) + 4 * std::sqrt(2.0) / 16)
          << name << " face " << f;
    }
  }
}

// Linear trajectories: a block travels along a straight line to its offset,
// so the longest path is the longest offset, up to the 1/16 px rounding of
// the four steps.
TEST(MotionExtent, LinearTrajectoriesTravelTheirOffsets) {
  const std::vector<std::uint8_t> bytes = read_stream("lossless_slide_linear");
  mm::bs::StreamMap map;
  std::string error;
  ASSERT_TRUE(mm::bs::scan_stream(bytes.data(), bytes.size(), map, error)) << error;
  Opened o(bytes);
  ASSERT_EQ(o.rc, 0);
  for (std::uint32_t id = 0; id < map.faces.size(); ++id) {
    mm::bs::Face face;
    ASSERT_TRUE(mm::bs::read_face(map.faces[id], map.header, map.header.node_count, face, error)) << error;
    double longest = 0;
    for (const mm::bs::Block& b : face.blocks) {
      ASSERT_FALSE(b.has_quadratic);
      longest = std::max(longest, std::hypot(double(b.linear_x), double(b.linear_y)) / mm::bs::kOffsetOne);
    }
    EXPECT_NEAR(o.extent(id, 0, 65536), longest, 4 * 0.75 / mm::bs::kOffsetOne) << "face " << id;
  }
}

TEST(MotionExtent, RefusesWhatIsNotThere) {
  Opened o(read_stream("lossless_slide_linear"));
  ASSERT_EQ(o.rc, 0);
  double px = 0;
  EXPECT_EQ(mmdec_motion_extent(o.ctx, 999, 0, 65536, &px), MMDEC_ERR(EBADMSG));
  EXPECT_NE(std::string(mmdec_last_error(o.ctx)).find("face 999"), std::string::npos)
      << mmdec_last_error(o.ctx);
  EXPECT_EQ(mmdec_motion_extent(o.ctx, 0, 0, 65537, &px), MMDEC_ERR(EBADMSG));
  EXPECT_EQ(mmdec_motion_extent(o.ctx, 0, 0, 65536, nullptr), MMDEC_ERR(EINVAL));
  EXPECT_EQ(mmdec_motion_extent(nullptr, 0, 0, 65536, &px), MMDEC_ERR(EINVAL));
}

}  // namespace
