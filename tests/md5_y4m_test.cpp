// The CLI helpers tools/common/md5 and tools/common/y4m_writer: MD5 against
// the RFC 1321 test suite and split-independence, Y4M against the exact byte
// layout and the standard BT.709 limited-range codes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "common/y4m_writer.h"
#include "mm/analysis/md5.h"
#include "mm/common/image.h"

namespace {

using mm::analysis::Md5;
using mm::cli::Y4mWriter;

std::string md5_hex(const std::string& s) {
  return mm::analysis::md5_hex(s.data(), s.size());
}

std::string hex(const std::array<std::uint8_t, 16>& digest) {
  std::string out;
  char buf[3];
  for (const std::uint8_t byte : digest) {
    std::snprintf(buf, sizeof buf, "%02x", unsigned(byte));
    out += buf;
  }
  return out;
}

// 200 bytes that are not all the same and cover many byte values.
std::vector<std::uint8_t> test_buffer() {
  std::vector<std::uint8_t> buf(200);
  for (std::size_t i = 0; i < buf.size(); ++i) buf[i] = std::uint8_t((i * 37 + 11) & 0xff);
  return buf;
}

TEST(Md5, Rfc1321TestSuite) {
  EXPECT_EQ(md5_hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5_hex("a"), "0cc175b9c0f1b6a831c399e269772661");
  EXPECT_EQ(md5_hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5_hex("message digest"), "f96b697d7cb7938d525a2f31aaf161d0");
  EXPECT_EQ(md5_hex("abcdefghijklmnopqrstuvwxyz"), "c3fcd3d76192e4007dfb496cca67e13b");
  EXPECT_EQ(md5_hex("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"),
            "d174ab98d277d9f5a5611c2c9f419d9f");
  EXPECT_EQ(md5_hex("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
            "57edf4a22be3c955ac49da2e2107b67a");
}

TEST(Md5, NullPointerWithZeroLengthIsTheEmptyMessage) {
  EXPECT_EQ(mm::analysis::md5_hex(nullptr, 0), "d41d8cd98f00b204e9800998ecf8427e");
  Md5 md5;
  md5.update(nullptr, 0);
  EXPECT_EQ(hex(md5.finish()), "d41d8cd98f00b204e9800998ecf8427e");
}

TEST(Md5, LengthsAroundThePaddingBoundaries) {
  // Reference digests from an independent implementation (Python hashlib)
  // for prefixes of test_buffer(): one or two padding blocks.
  const std::vector<std::uint8_t> buf = test_buffer();
  const struct {
    std::size_t n;
    const char* digest;
  } cases[] = {
      {55, "d872aa0473a24da995ce4ac518ade767"},  {56, "e23567645846677c205de80f9779081b"},
      {63, "4775b66278a8fc132ff80923378216cd"},  {64, "71e123b70c7aa64826fcfe472694cd1c"},
      {65, "5949948f26e35203661075214faa3966"},  {119, "87f72c7241c5fe218bb4df8c0aba3232"},
      {120, "bf240b8b7407fba3805adeec63a03b77"}, {128, "3e93b378458b77da96b2357c3bda8cc2"},
      {200, "f9914cd8b67085ceb02d1eba3ff2dc0c"},
  };
  for (const auto& c : cases) EXPECT_EQ(mm::analysis::md5_hex(buf.data(), c.n), c.digest) << "n = " << c.n;
}

TEST(Md5, AMillionAs) {
  const std::string a(1000000, 'a');
  EXPECT_EQ(md5_hex(a), "7707d6ae4e027c70eea2a935c2296f21");
}

TEST(Md5, IncrementalUpdatesMatchOneUpdateAtEverySplit) {
  const std::vector<std::uint8_t> buf = test_buffer();
  Md5 whole;
  whole.update(buf.data(), buf.size());
  const std::array<std::uint8_t, 16> expected = whole.finish();
  EXPECT_EQ(hex(expected), "f9914cd8b67085ceb02d1eba3ff2dc0c");

  for (std::size_t split = 0; split <= buf.size(); ++split) {
    Md5 md5;
    md5.update(buf.data(), split);
    md5.update(buf.data() + split, buf.size() - split);
    EXPECT_EQ(md5.finish(), expected) << "split at " << split;
  }
  // Three pieces, the middle one of every length at a few offsets.
  for (std::size_t first : {0u, 1u, 13u, 63u, 64u, 100u}) {
    for (std::size_t mid = 0; first + mid <= buf.size(); ++mid) {
      Md5 md5;
      md5.update(buf.data(), first);
      md5.update(buf.data() + first, mid);
      md5.update(buf.data() + first + mid, buf.size() - first - mid);
      EXPECT_EQ(md5.finish(), expected) << "pieces " << first << ", " << mid;
    }
  }
  // Byte by byte.
  Md5 bytes;
  for (const std::uint8_t byte : buf) bytes.update(&byte, 1);
  EXPECT_EQ(bytes.finish(), expected);
}

TEST(Md5, FinishResetsForTheNextMessage) {
  Md5 md5;
  md5.update("abc", 3);
  EXPECT_EQ(hex(md5.finish()), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(hex(md5.finish()), "d41d8cd98f00b204e9800998ecf8427e");
  md5.update("a", 1);
  EXPECT_EQ(hex(md5.finish()), "0cc175b9c0f1b6a831c399e269772661");
}

// Everything written to `f` so far, read back from the start.
std::vector<std::uint8_t> contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::vector<std::uint8_t> data;
  int c;
  while ((c = std::fgetc(f)) != EOF) data.push_back(std::uint8_t(c));
  return data;
}

void set(mm::RgbImage& img, int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  std::uint8_t* p = img.at(x, y);
  p[0] = r;
  p[1] = g;
  p[2] = b;
}

struct Yuv {
  int y, cb, cr;
};

// Pixel (x, y) of frame `frame` in a 4:4:4 stream whose frames start at
// `start` (after the header) and are `w` x `h`.
Yuv sample(const std::vector<std::uint8_t>& data, std::size_t start, int w, int h, int frame, int x, int y) {
  const std::size_t plane = std::size_t(w) * std::size_t(h);
  const std::size_t base = start + std::size_t(frame) * (6 + 3 * plane) + 6;
  const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
  return {data[base + i], data[base + plane + i], data[base + 2 * plane + i]};
}

TEST(Y4mWriter, TwoFramesOfA3x2Image) {
  mm::RgbImage first(3, 2), second(3, 2);
  set(first, 0, 0, 0, 0, 0);        // black
  set(first, 1, 0, 255, 255, 255);  // white
  set(first, 2, 0, 255, 0, 0);      // red
  set(first, 0, 1, 128, 128, 128);  // grey
  set(first, 1, 1, 0, 255, 0);      // green
  set(first, 2, 1, 0, 0, 255);      // blue
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const std::uint8_t v = std::uint8_t(40 * (y * 3 + x) + 7);
      set(second, x, y, v, v, v);  // greys only
    }
  }

  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Y4mWriter writer(f, 3, 2, 30000, 1001);
  ASSERT_TRUE(writer.write_frame(first));
  ASSERT_TRUE(writer.write_frame(second));
  const std::vector<std::uint8_t> data = contents(f);
  std::fclose(f);

  const std::string header = "YUV4MPEG2 W3 H2 F30000:1001 Ip A1:1 C444 XCOLORRANGE=LIMITED\n";
  ASSERT_EQ(data.size(), header.size() + 2 * (6 + 3 * 6));
  EXPECT_EQ(std::string(data.begin(), data.begin() + std::ptrdiff_t(header.size())), header);
  const std::size_t frame_bytes = 6 + 3 * 6;
  for (int frame = 0; frame < 2; ++frame) {
    const auto at = data.begin() + std::ptrdiff_t(header.size() + std::size_t(frame) * frame_bytes);
    EXPECT_EQ(std::string(at, at + 6), "FRAME\n") << "frame " << frame;
  }

  const std::size_t start = header.size();
  auto expect = [&](int frame, int x, int y, int ey, int ecb, int ecr, int tolerance) {
    const Yuv v = sample(data, start, 3, 2, frame, x, y);
    EXPECT_NEAR(v.y, ey, tolerance) << "frame " << frame << " (" << x << "," << y << ")";
    EXPECT_NEAR(v.cb, ecb, tolerance) << "frame " << frame << " (" << x << "," << y << ")";
    EXPECT_NEAR(v.cr, ecr, tolerance) << "frame " << frame << " (" << x << "," << y << ")";
  };
  expect(0, 0, 0, 16, 128, 128, 0);   // black
  expect(0, 1, 0, 235, 128, 128, 0);  // white
  // The standard BT.709 limited-range codes: red 63/102/240, green 173/42/26,
  // blue 32/240/118 (from 16 + 219 Kr etc.).
  expect(0, 2, 0, 63, 102, 240, 1);
  expect(0, 1, 1, 173, 42, 26, 1);
  expect(0, 2, 1, 32, 240, 118, 1);
  // Grey 128: 16 + 219 * 128 / 255 = 125.9, neutral chroma exactly.
  expect(0, 0, 1, 126, 128, 128, 0);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const int v = 40 * (y * 3 + x) + 7;
      const int ey = int(std::lround(16.0 + 219.0 * v / 255.0));
      expect(1, x, y, ey, 128, 128, 0);
    }
  }
}

TEST(Y4mWriter, ExactValuesForThePrimaries) {
  // With these constants red, green and blue come out exactly as the
  // commonly tabulated BT.709 8-bit codes.
  const auto red = mm::cli::rgb_to_bt709_limited(255, 0, 0);
  EXPECT_EQ(red.y, 63);
  EXPECT_EQ(red.cb, 102);
  EXPECT_EQ(red.cr, 240);
  const auto green = mm::cli::rgb_to_bt709_limited(0, 255, 0);
  EXPECT_EQ(green.y, 173);
  EXPECT_EQ(green.cb, 42);
  EXPECT_EQ(green.cr, 26);
  const auto blue = mm::cli::rgb_to_bt709_limited(0, 0, 255);
  EXPECT_EQ(blue.y, 32);
  EXPECT_EQ(blue.cb, 240);
  EXPECT_EQ(blue.cr, 118);
}

TEST(Y4mWriter, IntegerConversionMatchesTheRealFormulaOnAGrid) {
  const double kr = 0.2126, kb = 0.0722, kg = 1.0 - kr - kb;
  int worst = 0;
  for (int r = 0; r < 256; r += 5) {
    for (int g = 0; g < 256; g += 3) {
      for (int b = 0; b < 256; b += 7) {
        const double ey = (kr * r + kg * g + kb * b) / 255.0;
        const double ecb = (b / 255.0 - ey) / (2.0 * (1.0 - kb));
        const double ecr = (r / 255.0 - ey) / (2.0 * (1.0 - kr));
        const auto c = mm::cli::rgb_to_bt709_limited(std::uint8_t(r), std::uint8_t(g), std::uint8_t(b));
        // Exact rounding of the real value, up to floating-point noise at
        // exact halves: the integer result is within 0.5 (+ epsilon).
        const double dy = std::abs(c.y - (16.0 + 219.0 * ey));
        const double dcb = std::abs(c.cb - (128.0 + 224.0 * ecb));
        const double dcr = std::abs(c.cr - (128.0 + 224.0 * ecr));
        EXPECT_LE(dy, 0.5 + 1e-9);
        EXPECT_LE(dcb, 0.5 + 1e-9);
        EXPECT_LE(dcr, 0.5 + 1e-9);
        if (dy > 0.5 + 1e-9 || dcb > 0.5 + 1e-9 || dcr > 0.5 + 1e-9) {
          if (++worst > 5) return;  // keep the failure output short
        }
      }
    }
  }
}

TEST(Y4mWriter, OddSizesWork) {
  mm::RgbImage img(1, 1);
  set(img, 0, 0, 255, 255, 255);
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Y4mWriter writer(f, 1, 1, 25, 1);
  ASSERT_TRUE(writer.write_frame(img));
  const std::vector<std::uint8_t> data = contents(f);
  std::fclose(f);
  const std::string header = "YUV4MPEG2 W1 H1 F25:1 Ip A1:1 C444 XCOLORRANGE=LIMITED\n";
  ASSERT_EQ(data.size(), header.size() + 6 + 3);
  EXPECT_EQ(data[header.size() + 6], 235);
  EXPECT_EQ(data[header.size() + 7], 128);
  EXPECT_EQ(data[header.size() + 8], 128);
}

TEST(Y4mWriter, RejectsAFrameOfTheWrongSize) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Y4mWriter writer(f, 3, 2, 30, 1);
  EXPECT_FALSE(writer.write_frame(mm::RgbImage(2, 3)));
  EXPECT_TRUE(contents(f).empty());  // not even the header
  EXPECT_TRUE(writer.write_frame(mm::RgbImage(3, 2)));
  std::fclose(f);
}

TEST(Y4mWriter, ReportsWriteErrors) {
  // A stream opened for reading only: every fwrite fails.
  std::FILE* f = std::fopen("/dev/null", "rb");
  ASSERT_NE(f, nullptr);
  Y4mWriter writer(f, 3, 2, 30, 1);
  EXPECT_FALSE(writer.write_frame(mm::RgbImage(3, 2)));
  EXPECT_FALSE(writer.write_frame(mm::RgbImage(3, 2)));
  std::fclose(f);
}

}  // namespace
