#include "rd_scene.h"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "rd_shell.h"

namespace rd {
namespace {

namespace fs = std::filesystem;

nlohmann::json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

bool render_matches(const fs::path& transforms, const SceneRequest& request) {
  if (!fs::exists(transforms)) return false;
  try {
    const nlohmann::json doc = read_json(transforms);
    const nlohmann::json& meta = doc.at("mm_scene");
    return meta.at("path") == request.path && meta.value("supersample", 1) == request.supersample &&
           !meta.value("sky", false) && doc.at("w") == request.width && doc.at("h") == request.height &&
           doc.at("frames").size() == std::size_t(request.frames);
  } catch (const std::exception&) {
    return false;
  }
}

// ffmpeg reads numbered images through a printf pattern. The frame names of
// transforms.json must be one directory, one prefix and suffix, and
// consecutive numbers of one width: "images/frame_%05d.png" from 0 (or S).
std::string image2_input(const std::vector<fs::path>& images, double fps) {
  const fs::path& first = images.front();
  const std::string name = first.filename().string();
  const std::size_t end = name.find_last_of("0123456789");
  if (end == std::string::npos) throw std::runtime_error(first.string() + ": no frame number in the name");
  std::size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  const std::string prefix = name.substr(0, begin), suffix = name.substr(end + 1);
  const int digits = int(end + 1 - begin);
  const long start = std::stol(name.substr(begin, std::size_t(digits)));
  for (std::size_t i = 0; i < images.size(); ++i) {
    char number[32];
    std::snprintf(number, sizeof number, "%0*ld", digits, start + long(i));
    if (images[i] != first.parent_path() / (prefix + number + suffix))
      throw std::runtime_error(images[i].string() + ": frame names do not follow " + prefix + "%0" +
                               std::to_string(digits) + "d" + suffix + " from " + std::to_string(start));
  }
  auto escape_percent = [](const std::string& s) {
    std::string out;
    for (const char c : s) out += c == '%' ? std::string("%%") : std::string(1, c);
    return out;
  };
  const std::string pattern = (first.parent_path() / (escape_percent(prefix) + "%0" + std::to_string(digits) +
                                                      "d" + escape_percent(suffix)))
                                  .string();
  char rate[32];
  std::snprintf(rate, sizeof rate, "%g", fps);
  return std::string("-framerate ") + rate + " -start_number " + std::to_string(start) + " -i " +
         quote(pattern);
}

}  // namespace

Scene prepare_scene(const fs::path& mmscene, const SceneRequest& request, const fs::path& dir, bool reuse) {
  Scene scene;
  scene.dir = dir;
  scene.transforms = dir / "transforms.json";
  if (reuse && render_matches(scene.transforms, request)) {
    std::fprintf(stderr, "[%s] reusing the render in %s\n", request.path.c_str(), dir.c_str());
  } else {
    std::fprintf(stderr, "[%s] rendering %d frames at %dx%d, supersample %d\n", request.path.c_str(),
                 request.frames, request.width, request.height, request.supersample);
    const double s = run(quote(mmscene) + " --path " + quote(request.path) + " --frames " +
                         std::to_string(request.frames) + " --size " + std::to_string(request.width) + "x" +
                         std::to_string(request.height) + " --supersample " +
                         std::to_string(request.supersample) + " -o " + quote(dir));
    std::fprintf(stderr, "[%s] rendered in %.1f s\n", request.path.c_str(), s);
  }
  const nlohmann::json doc = read_json(scene.transforms);
  for (const nlohmann::json& frame : doc.at("frames"))
    scene.images.push_back(dir / frame.at("file_path").get<std::string>());
  if (scene.images.size() != std::size_t(request.frames))
    throw std::runtime_error(scene.transforms.string() + ": " + std::to_string(scene.images.size()) +
                             " frames, asked for " + std::to_string(request.frames));
  scene.ffmpeg_input = image2_input(scene.images, request.fps);
  scene.reference = read_images(scene.images);
  for (std::size_t i = 0; i < scene.reference.size(); ++i)
    if (scene.reference[i].cols != request.width || scene.reference[i].rows != request.height)
      throw std::runtime_error(scene.images[i].string() + ": not " + std::to_string(request.width) + "x" +
                               std::to_string(request.height));
  return scene;
}

}  // namespace rd
