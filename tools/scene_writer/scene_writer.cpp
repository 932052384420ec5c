#include "scene_writer/scene_writer.h"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "io/image_io.h"

namespace mm::scene {
namespace {

namespace fs = std::filesystem;

std::string frame_name(int i, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05d.%s", i, ext);
  return buf;
}

// nerfstudio writes transform_matrix as a list of rows; GLM is column-major.
nlohmann::json rows_of(const glm::dmat4& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m[0][r], m[1][r], m[2][r], m[3][r]});
  return rows;
}

// Renders frame `i` from `cam` into dir/images and dir/depth, if the subset
// asks for it; its transforms.json entry (a camera only if not rendered).
nlohmann::json write_frame(const fs::path& dir, int i, const Camera& cam, const RenderSettings& render,
                           const FrameSubset& subset, SubsetReport& report) {
  nlohmann::json camera_only = {{"transform_matrix", rows_of(cam.cam_to_world)}};
  // Not rendered: no files of an earlier run may pose as this frame.
  const auto forget = [&] {
    fs::remove(dir / "images" / frame_name(i, "png"));
    fs::remove(dir / "depth" / frame_name(i, "exr"));
    return camera_only;
  };
  report.rendered.push_back(false);
  report.rays.push_back(0);
  report.masked_pixels.push_back(0);
  if (subset.only_frames && !std::binary_search(subset.only_frames->begin(), subset.only_frames->end(), i))
    return forget();
  RenderedFrame f;
  if (subset.pixel_masks) {
    const fs::path mask_file = *subset.pixel_masks / frame_name(i, "png");
    if (!fs::exists(mask_file)) return forget();
    const RgbImage m = io::read_rgb8(mask_file);
    if (m.width != render.width || m.height != render.height)
      throw std::runtime_error("--pixels: " + mask_file.string() + " is " + std::to_string(m.width) + "x" +
                               std::to_string(m.height) + ", the frames are " + std::to_string(render.width) +
                               "x" + std::to_string(render.height));
    std::vector<std::uint8_t> mask(std::size_t(m.width) * std::size_t(m.height));
    std::uint64_t count = 0;
    for (int y = 0; y < m.height; ++y)
      for (int x = 0; x < m.width; ++x) {
        const bool on = m.at(x, y)[0] != 0;
        mask[std::size_t(y) * std::size_t(m.width) + std::size_t(x)] = on ? 255 : 0;
        count += on;
      }
    f = render_museum(cam, render, mask);
    report.masked_pixels.back() = count;
  } else {
    f = render_museum(cam, render);
    report.masked_pixels.back() = std::uint64_t(render.width) * std::uint64_t(render.height);
  }
  report.rendered.back() = true;
  report.rays.back() = f.rays;
  report.total_rays += f.rays;
  ++report.frames_rendered;
  const std::string image = "images/" + frame_name(i, "png");
  const std::string depth = "depth/" + frame_name(i, "exr");
  if (!f.alpha.empty())
    io::write_png(dir / image, f.color, f.alpha);
  else
    io::write_png(dir / image, f.color);
  io::write_depth_exr(dir / depth, f.depth);
  return {{"file_path", image}, {"depth_file_path", depth}, {"transform_matrix", rows_of(cam.cam_to_world)}};
}

// transforms.json's record of a subset.
void describe_subset(nlohmann::json& doc, const RenderSettings& render, const FrameSubset& subset,
                     const SubsetReport& report) {
  if (render.glossy) doc["mm_scene"]["glossy"] = true;
  if (subset.only_frames || subset.pixel_masks) {
    doc["mm_scene"]["frames_rendered"] = report.frames_rendered;
    doc["mm_scene"]["rays"] = report.total_rays;
  }
  if (subset.pixel_masks) doc["mm_scene"]["pixels"] = true;
}

void prepare(const fs::path& dir) {
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "depth");
  // A stale transforms.json would describe frames we are about to replace.
  fs::remove(dir / "transforms.json");
}

}  // namespace

SubsetReport write_cameras(const fs::path& dir, const std::vector<Camera>& cameras, const RenderSettings& render,
                           const ProgressFn& progress, const FrameSubset& subset) {
  prepare(dir);
  SubsetReport report;
  nlohmann::json frames = nlohmann::json::array();
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    nlohmann::json entry = write_frame(dir, int(i), cameras[i], render, subset, report);
    const Intrinsics& k = cameras[i].k;
    entry["fl_x"] = k.fx;
    entry["fl_y"] = k.fy;
    entry["cx"] = k.cx;
    entry["cy"] = k.cy;
    frames.push_back(std::move(entry));
    if (progress) progress(int(i) + 1, int(cameras.size()));
  }
  nlohmann::json doc = {{"camera_model", "OPENCV"},
                        {"w", render.width},
                        {"h", render.height},
                        {"depth_kind", "planar"},
                        {"depth_unit_scale_factor", 1.0},
                        {"mm_scene",
                         {{"generator", "mmscene"},
                          {"scene", "museum"},
                          {"path", "cameras"},
                          {"supersample", render.supersample},
                          {"sky", render.open_sky}}},
                        {"frames", std::move(frames)}};
  if (render.sprite) doc["mm_scene"]["sprite"] = true;
  describe_subset(doc, render, subset, report);
  io::write_text_file(dir / "transforms.json", doc.dump(2) + "\n");
  return report;
}

SubsetReport write_sequence(const fs::path& dir, const SequenceSettings& s, const ProgressFn& progress) {
  const std::vector<PathFrame> path = make_camera_path(s.path, s.frames, s.lattice);
  prepare(dir);
  SubsetReport report;

  Camera cam;
  cam.k = default_intrinsics(s.render.width, s.render.height);
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < s.frames; ++i) {
    cam.cam_to_world = path[size_t(i)].cam_to_world;
    nlohmann::json entry = write_frame(dir, i, cam, s.render, s.subset, report);
    if (s.path == PathKind::grid)
      entry["lattice_index"] = {path[size_t(i)].lattice_col, path[size_t(i)].lattice_row};
    frames.push_back(std::move(entry));
    if (progress) progress(i + 1, s.frames);
  }

  nlohmann::json doc = {
      {"camera_model", "OPENCV"},
      {"fl_x", cam.k.fx},
      {"fl_y", cam.k.fy},
      {"cx", cam.k.cx},
      {"cy", cam.k.cy},
      {"w", s.render.width},
      {"h", s.render.height},
      {"k1", 0.0},
      {"k2", 0.0},
      {"p1", 0.0},
      {"p2", 0.0},
      {"depth_kind", "planar"},
      {"depth_unit_scale_factor", 1.0},
      {"mm_scene",
       {{"generator", "mmscene"},
        {"scene", "museum"},
        {"path", path_kind_name(s.path)},
        {"supersample", s.render.supersample},
        {"sky", s.render.open_sky}}},
      {"frames", std::move(frames)},
  };
  if (s.render.sprite) doc["mm_scene"]["sprite"] = true;
  if (s.path == PathKind::grid) doc["mm_scene"]["lattice"] = {s.lattice.cols, s.lattice.rows};
  describe_subset(doc, s.render, s.subset, report);
  io::write_text_file(dir / "transforms.json", doc.dump(2) + "\n");
  return report;
}

}  // namespace mm::scene
