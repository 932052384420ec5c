// The sequence reader on tiny fixtures written here: a valid sequence must
// come through exactly (matrix layout, sky handling, depth conversions), and
// every kind of bad input must fail with a message naming the file, the frame
// and the problem.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "input/sequence_reader.h"
#include "io/image_io.h"

namespace {

namespace fs = std::filesystem;
using mm::input::InputError;
using nlohmann::json;

constexpr int kW = 8, kH = 6;
constexpr float kInf = std::numeric_limits<float>::infinity();

// A fresh directory per test, named after it.
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir =
      fs::path(MM_TEST_TMPDIR) / "input_reader" / (std::string(info->test_suite_name()) + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "depth");
  return dir;
}

std::string image_name(int i) {
  return "images/frame_0000" + std::to_string(i) + ".png";
}
std::string depth_name(int i) {
  return "depth/frame_0000" + std::to_string(i) + ".exr";
}

json rows(const glm::dmat3& r, const glm::dvec3& t) {
  // Row-major, as nerfstudio writes it; GLM indexes [column][row].
  json m = json::array();
  for (int row = 0; row < 3; ++row) m.push_back({r[0][row], r[1][row], r[2][row], t[row]});
  m.push_back({0, 0, 0, 1});
  return m;
}

// Two frames, global intrinsics, identity poses shifted along x.
json valid_doc() {
  json doc = {{"fl_x", 4.0}, {"fl_y", 5.0}, {"cx", 4.0}, {"cy", 3.0}, {"w", kW}, {"h", kH}};
  doc["frames"] = json::array();
  for (int i = 0; i < 2; ++i) {
    doc["frames"].push_back({{"file_path", image_name(i)},
                             {"depth_file_path", depth_name(i)},
                             {"transform_matrix", rows(glm::dmat3(1.0), {double(i), 0, 0})}});
  }
  return doc;
}

mm::RgbImage colour_image(int w, int h, int seed) {
  mm::RgbImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.at(x, y);
      p[0] = std::uint8_t(10 * x + seed);
      p[1] = std::uint8_t(20 * y + seed);
      p[2] = std::uint8_t(seed);
    }
  return img;
}

mm::DepthImage constant_depth(int w, int h, float value) {
  mm::DepthImage d(w, h);
  for (float& v : d.values) v = value;
  return d;
}

void write_json(const fs::path& path, const json& doc) {
  mm::io::write_text_file(path, doc.dump(2));
}

// Writes doc plus colour and constant depth 2.5 for every frame; returns the json path.
fs::path write_fixture(const fs::path& dir, const json& doc) {
  for (int i = 0; i < int(doc["frames"].size()); ++i) {
    mm::io::write_png(dir / image_name(i), colour_image(kW, kH, i));
    mm::io::write_depth_exr(dir / depth_name(i), constant_depth(kW, kH, 2.5f));
  }
  const fs::path path = dir / "transforms.json";
  write_json(path, doc);
  return path;
}

// The InputError message `f` throws (a failure if it throws none).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

void expect_contains(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& part : parts)
    EXPECT_NE(message.find(part), std::string::npos) << "\"" << part << "\" not in: " << message;
}

std::string read_error(const fs::path& json_path) {
  return error_of([&] { mm::input::read_sequence(json_path); });
}

std::string load_error(const fs::path& json_path, std::size_t frame) {
  const mm::input::SequenceInfo seq = mm::input::read_sequence(json_path);
  return error_of([&] { mm::input::load_frame(seq, frame); });
}

TEST(InputReader, ValidSequenceLoads) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["far"] = 100.0;
  // A rotation by 90 degrees about z (not symmetric, so a transpose shows)
  // and the translation (1, 2, 3) in the last column.
  const glm::dmat3 rz(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  doc["frames"][0]["transform_matrix"] = rows(rz, {1, 2, 3});
  doc["frames"][1]["lattice_index"] = {2, 1};
  doc["frames"][1]["fl_x"] = 6.0;  // per-frame override
  const fs::path path = write_fixture(dir, doc);
  mm::DepthImage depth = constant_depth(kW, kH, 2.5f);
  depth.at(0, 0) = 0.0f;
  depth.at(1, 0) = kInf;
  depth.at(2, 0) = 100.5f;  // beyond far
  depth.at(3, 0) = 100.0f;  // at far: still a surface
  mm::io::write_depth_exr(dir / depth_name(1), depth);

  const mm::input::SequenceInfo seq = mm::input::read_sequence(path);
  EXPECT_EQ(seq.json_path, path);
  EXPECT_EQ(seq.width, kW);
  EXPECT_EQ(seq.height, kH);
  EXPECT_EQ(seq.depth_kind, mm::input::DepthKind::planar);
  EXPECT_EQ(seq.far, 100.0);
  EXPECT_EQ(seq.depth_scale, 1.0);
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_EQ(seq.frames[0].image_path, dir / image_name(0));
  EXPECT_EQ(seq.frames[1].depth_path, dir / depth_name(1));

  const mm::Camera& c0 = seq.frames[0].camera;
  EXPECT_EQ(c0.k.fx, 4.0);
  EXPECT_EQ(c0.k.fy, 5.0);
  EXPECT_EQ(c0.k.cx, 4.0);
  EXPECT_EQ(c0.k.cy, 3.0);
  EXPECT_EQ(seq.frames[1].camera.k.fx, 6.0);
  EXPECT_EQ(seq.frames[1].camera.k.fy, 5.0);
  EXPECT_EQ(c0.cam_to_world[3], glm::dvec4(1, 2, 3, 1));
  EXPECT_EQ(c0.cam_to_world[0], glm::dvec4(0, 1, 0, 0));  // camera +x maps to world +y
  EXPECT_EQ(c0.cam_to_world[1], glm::dvec4(-1, 0, 0, 0));
  EXPECT_EQ(c0.cam_to_world[2], glm::dvec4(0, 0, 1, 0));
  EXPECT_EQ(seq.frames[1].camera.cam_to_world[3], glm::dvec4(1, 0, 0, 1));
  EXPECT_EQ(seq.frames[0].lattice_col, -1);
  EXPECT_EQ(seq.frames[0].lattice_row, -1);
  EXPECT_EQ(seq.frames[1].lattice_col, 2);
  EXPECT_EQ(seq.frames[1].lattice_row, 1);

  const mm::input::FrameData f0 = mm::input::load_frame(seq, 0);
  EXPECT_EQ(f0.color.width, kW);
  EXPECT_EQ(f0.depth.height, kH);
  EXPECT_EQ(f0.color.at(3, 2)[0], 30);
  EXPECT_EQ(f0.color.at(3, 2)[1], 40);
  for (float v : f0.depth.values) EXPECT_EQ(v, 2.5f);

  const mm::input::FrameData f1 = mm::input::load_frame(seq, 1);
  EXPECT_EQ(f1.color.at(3, 2)[2], 1);
  EXPECT_EQ(f1.depth.at(0, 0), mm::kSkyDepth);
  EXPECT_EQ(f1.depth.at(1, 0), mm::kSkyDepth);
  EXPECT_EQ(f1.depth.at(2, 0), mm::kSkyDepth);
  EXPECT_EQ(f1.depth.at(3, 0), 100.0f);
  EXPECT_EQ(f1.depth.at(4, 0), 2.5f);
}

TEST(InputReader, MissingJsonFile) {
  const fs::path path = test_dir() / "no_such.json";
  expect_contains(read_error(path), {path.string(), "file not found"});
}

TEST(InputReader, InvalidJson) {
  const fs::path path = test_dir() / "transforms.json";
  mm::io::write_text_file(path, "{ \"fl_x\": 4,, }");
  expect_contains(read_error(path), {path.string(), "invalid JSON", "parse error"});
}

TEST(InputReader, MissingColourFile) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  fs::remove(dir / image_name(1));
  expect_contains(read_error(path), {path.string(), "frame 1", "file not found", "frame_00001.png"});
}

TEST(InputReader, MissingDepthFile) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  fs::remove(dir / depth_name(1));
  expect_contains(read_error(path), {path.string(), "frame 1", "file not found", "frame_00001.exr"});
}

TEST(InputReader, ColourSizeMismatch) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  mm::io::write_png(dir / image_name(1), colour_image(4, 3, 0));
  expect_contains(load_error(path, 1),
                  {path.string(), "frame 1", "frame_00001.png", "size mismatch", "is 4x3, expected 8x6"});
}

TEST(InputReader, DepthSizeMismatch) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  mm::io::write_depth_exr(dir / depth_name(1), constant_depth(kW, kH + 1, 1.0f));
  expect_contains(load_error(path, 1),
                  {path.string(), "frame 1", "frame_00001.exr", "size mismatch", "is 8x7, expected 8x6"});
}

TEST(InputReader, NanDepth) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  mm::DepthImage depth = constant_depth(kW, kH, 1.0f);
  depth.at(3, 2) = std::numeric_limits<float>::quiet_NaN();
  mm::io::write_depth_exr(dir / depth_name(1), depth);
  expect_contains(load_error(path, 1), {path.string(), "frame 1", "frame_00001.exr", "NaN depth", "(3, 2)"});
}

TEST(InputReader, NegativeDepth) {
  const fs::path dir = test_dir();
  const fs::path path = write_fixture(dir, valid_doc());
  mm::DepthImage depth = constant_depth(kW, kH, 1.0f);
  depth.at(5, 4) = -0.25f;
  mm::io::write_depth_exr(dir / depth_name(1), depth);
  expect_contains(load_error(path, 1),
                  {path.string(), "frame 1", "frame_00001.exr", "negative depth", "(5, 4)"});

  depth.at(5, 4) = 1.0f;
  depth.at(0, 1) = -kInf;
  mm::io::write_depth_exr(dir / depth_name(1), depth);
  expect_contains(load_error(path, 1), {"negative depth", "(0, 1)"});
}

TEST(InputReader, SingularMatrix) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  // Rank 2: the third row of the rotation is zero.
  doc["frames"][1]["transform_matrix"] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 1}};
  expect_contains(read_error(write_fixture(dir, doc)), {"transforms.json", "frame 1", "singular"});
}

TEST(InputReader, NonOrthonormalMatrix) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  // A shear: determinant 1, so only the orthonormality check can catch it.
  doc["frames"][1]["transform_matrix"] = {{1, 0.1, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  expect_contains(read_error(write_fixture(dir, doc)), {"transforms.json", "frame 1", "not orthonormal"});
}

TEST(InputReader, MissingRequiredField) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc.erase("fl_x");
  const fs::path path = write_fixture(dir, doc);
  expect_contains(read_error(path), {path.string(), "frame 0", "missing field", "\"fl_x\""});
}

TEST(InputReader, RayDepthBecomesPlanar) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["depth_kind"] = "ray";
  const fs::path path = write_fixture(dir, doc);
  // Ray lengths of a fronto-parallel plane at planar depth z: every pixel must
  // read back as z. The ray length is measured here with camera.h's unproject.
  const double z = 2.0;
  const mm::input::SequenceInfo seq = mm::input::read_sequence(path);
  const mm::Camera& cam = seq.frames[0].camera;
  const glm::dvec3 origin(cam.cam_to_world[3]);
  mm::DepthImage ray(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      ray.at(x, y) = float(glm::length(mm::unproject(cam, x + 0.5, y + 0.5, z) - origin));
  mm::io::write_depth_exr(dir / depth_name(0), ray);

  // Off-centre corner pixel (7, 0) by hand: centre (7.5, 0.5), cx 4, cy 3.
  const double a = 3.5 / 4.0, b = -2.5 / 5.0;
  EXPECT_NEAR(ray.at(7, 0), z * std::sqrt(a * a + b * b + 1.0), 1e-5);

  const mm::input::FrameData f = mm::input::load_frame(seq, 0);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) EXPECT_NEAR(f.depth.at(x, y), z, 1e-5) << x << ", " << y;
}

TEST(InputReader, DepthUnitScaleFactor) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["depth_unit_scale_factor"] = 0.001;  // millimetres
  doc["far"] = 10.0;
  const fs::path path = write_fixture(dir, doc);
  mm::DepthImage depth = constant_depth(kW, kH, 2500.0f);
  depth.at(1, 1) = 20000.0f;  // 20 m, beyond far once scaled
  mm::io::write_depth_exr(dir / depth_name(0), depth);
  const mm::input::FrameData f = mm::input::load_frame(mm::input::read_sequence(path), 0);
  EXPECT_NEAR(f.depth.at(0, 0), 2.5f, 1e-6);
  EXPECT_EQ(f.depth.at(1, 1), mm::kSkyDepth);
}

// Smaller checks of the remaining validation.

TEST(InputReader, FrameIndexOutOfRange) {
  const fs::path path = write_fixture(test_dir(), valid_doc());
  expect_contains(load_error(path, 2), {path.string(), "frame 2", "out of range"});
}

TEST(InputReader, PerFrameSizeMustMatch) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["frames"][1]["w"] = 16;
  expect_contains(read_error(write_fixture(dir, doc)), {"frame 1", "16x6", "8x6"});
}

TEST(InputReader, BadMatrixShapeAndBottomRow) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["frames"][1]["transform_matrix"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const fs::path path = write_fixture(dir, doc);
  expect_contains(read_error(path), {"frame 1", "transform_matrix", "4x4"});
  doc["frames"][1]["transform_matrix"] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}};
  write_json(path, doc);
  expect_contains(read_error(path), {"frame 1", "bottom row"});
}

TEST(InputReader, BadTopLevelFields) {
  const fs::path path = write_fixture(test_dir(), valid_doc());
  json doc = valid_doc();
  doc["frames"] = json::array();
  write_json(path, doc);
  expect_contains(read_error(path), {path.string(), "\"frames\"", "empty"});

  doc = valid_doc();
  doc["w"] = 0;
  write_json(path, doc);
  expect_contains(read_error(path), {"\"w\"", "at least 1"});

  doc = valid_doc();
  doc["fl_y"] = -5.0;
  write_json(path, doc);
  expect_contains(read_error(path), {"\"fl_y\"", "positive"});

  doc = valid_doc();
  doc["depth_kind"] = "radial";
  write_json(path, doc);
  expect_contains(read_error(path), {"\"depth_kind\"", "radial"});
}

}  // namespace

namespace {

TEST(InputReader, AcceptsNerfSyntheticStyle) {
  // camera_angle_x instead of focal lengths, no w/h (taken from the image),
  // no cx/cy (the centre), and an image path without its extension.
  const fs::path dir = test_dir();
  json doc = valid_doc();
  for (const char* k : {"fl_x", "fl_y", "cx", "cy", "w", "h"}) doc.erase(k);
  doc["camera_angle_x"] = 2 * std::atan(0.5);  // fl_x = 0.5 w / 0.5 = w
  write_fixture(dir, doc);
  std::string bare = image_name(0);
  bare = bare.substr(0, bare.rfind('.'));
  doc["frames"][0]["file_path"] = bare;
  const fs::path path = dir / "transforms.json";
  std::ofstream(path) << doc.dump();
  const mm::input::SequenceInfo seq = mm::input::read_sequence(path);
  EXPECT_EQ(seq.width, kW);
  EXPECT_EQ(seq.height, kH);
  EXPECT_NEAR(seq.frames[0].camera.k.fx, double(kW), 1e-9);
  EXPECT_NEAR(seq.frames[0].camera.k.fy, double(kW), 1e-9);
  EXPECT_EQ(seq.frames[0].camera.k.cx, 0.5 * kW);
  EXPECT_EQ(seq.frames[0].camera.k.cy, 0.5 * kH);
  EXPECT_EQ(seq.frames[0].image_path, dir / image_name(0));
}

}  // namespace

// Issue 18: a frame without "file_path" was not rendered; it is a camera,
// with or without its depth.
TEST(InputReader, FramesThatWereNotRenderedAreCameras) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["frames"].push_back({{"depth_file_path", depth_name(2)},
                           {"transform_matrix", rows(glm::dmat3(1.0), {2.0, 0, 0})}});
  doc["frames"].push_back({{"transform_matrix", rows(glm::dmat3(1.0), {3.0, 0, 0})}});
  const fs::path path = write_fixture(dir, doc);  // writes images for frames 2 and 3 too; they are not named
  const mm::input::SequenceInfo seq = mm::input::read_sequence(path);
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_TRUE(seq.frames[0].rendered());
  EXPECT_FALSE(seq.frames[2].rendered());
  EXPECT_FALSE(seq.frames[3].rendered());
  EXPECT_TRUE(seq.frames[3].depth_path.empty());
  EXPECT_EQ(mm::input::load_depth(seq, 2).at(1, 1), 2.5f);
  expect_contains(error_of([&] { mm::input::load_frame(seq, 2); }),
                  {path.string(), "frame 2", "\"file_path\"", "not rendered"});
  expect_contains(error_of([&] { mm::input::load_depth(seq, 3); }),
                  {path.string(), "frame 3", "\"depth_file_path\""});
}

TEST(InputReader, ColourWithoutDepthAndCamerasWithoutSize) {
  const fs::path dir = test_dir();
  json doc = valid_doc();
  doc["frames"][1].erase("depth_file_path");
  expect_contains(read_error(write_fixture(dir, doc)), {"frame 1", "\"depth_file_path\""});
  json sizeless = valid_doc();
  sizeless.erase("w");
  sizeless.erase("h");
  sizeless["frames"][1].erase("file_path");
  sizeless["frames"][1].erase("depth_file_path");
  expect_contains(read_error(write_fixture(dir, sizeless)), {"frame 1", "image size"});
  // Without colour, the size comes from the depth image.
  sizeless["frames"][1]["depth_file_path"] = depth_name(1);
  EXPECT_EQ(mm::input::read_sequence(write_fixture(dir, sizeless)).width, kW);
}
