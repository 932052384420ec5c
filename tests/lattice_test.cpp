// 2D lattices of viewpoints (paper Figure 10): every view of a 5 x 3 lattice
// made from nodes two positions apart. Views at nodes are the nodes; views
// between them, made from their triangle's three nodes, must beat showing
// the nearest node by at least 8 dB.
#include <gtest/gtest.h>

#include <cmath>

#include "mm/analysis/metrics.h"
#include "mm/encoder/lattice_encoder.h"
#include "mm/scene/camera_path.h"
#include "mm/scene/render.h"
#include "mmdec/mmdec.h"
#include "museum_lattice.h"

namespace {

using Lattice = mm::testing::MuseumLattice;

Lattice render_lattice(int cols, int rows, int w, int h) {
  return mm::testing::render_museum_lattice(cols, rows, w, h);
}

mm::enc::FrameSource source_of(const Lattice& l) {
  return l.source();
}

TEST(Lattice, ViewsBetweenNodesBeatTheNearestNodeByEightDb) {
  const Lattice l = render_lattice(5, 3, 192, 120);
  mm::enc::LatticeSettings settings;
  settings.step = 2;
  mm::enc::LatticeStats stats;
  const std::vector<std::uint8_t> bytes = mm::enc::encode_lattice(source_of(l), settings, stats);
  EXPECT_EQ(stats.nodes, 6u);  // columns 0, 2, 4 x rows 0, 2
  EXPECT_EQ(stats.faces, 4u);  // two triangles per cell, 2 x 1 cells
  MmdecSettings s;
  mmdec_default_settings(&s);
  MmdecContext* c = nullptr;
  ASSERT_EQ(mmdec_open(&c, bytes.data(), bytes.size(), &s), 0) << mmdec_last_error(c);
  mm::analysis::PsnrAccumulator views, nearest;
  for (std::uint32_t i = 0; i < l.frames.size(); ++i) {
    MmdecPicture p;
    ASSERT_EQ(mmdec_decode_frame(c, i, &p), 0) << mmdec_last_error(c);
    mm::RgbImage img = l.frames[i].color;
    std::copy_n(p.data, img.pixels.size(), img.pixels.begin());
    mmdec_picture_unref(&p);
    const int col = l.poses[i].lattice_col, row = l.poses[i].lattice_row;
    if (col % 2 == 0 && row % 2 == 0) {
      EXPECT_EQ(img.pixels, l.frames[i].color.pixels) << "node (" << col << ", " << row << ") is lossless";
      continue;
    }
    // The nearest node in lattice units (ties to the lower index).
    const int nc = std::clamp(int(std::lround(col / 2.0 - 0.01)) * 2, 0, 4);
    const int nr = std::clamp(int(std::lround(row / 2.0 - 0.01)) * 2, 0, 2);
    const std::size_t node_frame = std::size_t(nr * 5 + nc);
    views.add(mm::analysis::psnr(img, l.frames[i].color));
    nearest.add(mm::analysis::psnr(l.frames[node_frame].color, l.frames[i].color));
  }
  mmdec_close(&c);
  std::printf("5x3 lattice, nodes 2 apart: views between nodes %.2f dB, nearest node %.2f dB; %zu bytes\n",
              views.total().rgb, nearest.total().rgb, bytes.size());
  EXPECT_GE(views.total().rgb, nearest.total().rgb + 8.0);
}

TEST(Lattice, IncompleteLatticesAreRefusedByName) {
  Lattice l = render_lattice(3, 2, 16, 16);
  l.poses[4].lattice_col = 0;  // (1, 1) becomes a second (0, 1)
  mm::enc::LatticeStats stats;
  try {
    mm::enc::encode_lattice(source_of(l), {}, stats);
    FAIL() << "a lattice with a position twice was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("share lattice position (0, 1)"), std::string::npos) << e.what();
  }
}

}  // namespace
