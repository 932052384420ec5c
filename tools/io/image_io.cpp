#include "io/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <string>

namespace mm::io {
namespace {

namespace fs = std::filesystem;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

[[noreturn]] void fail(const fs::path& path, const std::string& problem) {
  throw ImageError(path.string() + ": " + problem);
}

// A sibling name unique to this process, keeping the extension so OpenImageIO
// picks the right format.
fs::path temporary_sibling(const fs::path& path) {
  static std::mt19937_64 rng(std::random_device{}());
  return path.parent_path() /
         (path.stem().string() + ".tmp" + std::to_string(rng() % 1000000) + path.extension().string());
}

void commit(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    fail(path, "cannot move the finished file into place");
  }
}

std::unique_ptr<ImageInput> open_input(const fs::path& path) {
  if (!fs::exists(path)) fail(path, "file not found");
  auto in = ImageInput::open(path.string());
  if (!in) fail(path, "cannot read image: " + OIIO::geterror());
  return in;
}

void write_image(const fs::path& path, const ImageSpec& spec, TypeDesc type, const void* data) {
  const fs::path tmp = temporary_sibling(path);
  auto out = ImageOutput::create(tmp.string());
  if (!out) fail(path, "no writer for this format: " + OIIO::geterror());
  // OpenImageIO's PNG writer does not report a failed fwrite: on a full disk
  // it left a truncated PNG and success. Writers that can write to memory
  // do so, and the bytes are written (and checked) by write_binary_file.
  if (out->supports("ioproxy")) {
    OIIO::Filesystem::IOVecOutput memory;
    if (!out->set_ioproxy(&memory) || !out->open(tmp.string(), spec) || !out->write_image(type, data) ||
        !out->close())
      fail(path, "cannot write image: " + out->geterror());
    write_binary_file(path, std::vector<std::uint8_t>(memory.buffer().begin(), memory.buffer().end()));
    return;
  }
  const bool ok = out->open(tmp.string(), spec) && out->write_image(type, data) && out->close();
  if (!ok) {
    const std::string why = out->geterror();
    std::error_code ec;
    fs::remove(tmp, ec);
    fail(path, "cannot write image: " + why);
  }
  commit(tmp, path);
}

}  // namespace

std::pair<int, int> image_size(const fs::path& path) {
  auto in = open_input(path);
  return {in->spec().width, in->spec().height};
}

RgbImage read_rgb8(const fs::path& path) {
  auto in = open_input(path);
  const ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1) fail(path, "image has no pixels");
  RgbImage img(spec.width, spec.height);
  const int nch = spec.nchannels;
  std::vector<std::uint8_t> raw(size_t(spec.width) * size_t(spec.height) * size_t(nch));
  if (!in->read_image(0, 0, 0, nch, TypeDesc::UINT8, raw.data()))
    fail(path, "cannot decode image: " + in->geterror());
  for (size_t i = 0, n = size_t(spec.width) * size_t(spec.height); i < n; ++i) {
    for (int c = 0; c < 3; ++c)
      img.pixels[i * 3 + size_t(c)] = raw[i * size_t(nch) + size_t(nch >= 3 ? c : 0)];
  }
  return img;
}

bool read_rgba8(const fs::path& path, RgbImage& rgb, std::vector<std::uint8_t>& alpha) {
  auto in = open_input(path);
  const ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1) fail(path, "image has no pixels");
  const int nch = spec.nchannels;
  std::vector<std::uint8_t> raw(size_t(spec.width) * size_t(spec.height) * size_t(nch));
  if (!in->read_image(0, 0, 0, nch, TypeDesc::UINT8, raw.data()))
    fail(path, "cannot decode image: " + in->geterror());
  const size_t n = size_t(spec.width) * size_t(spec.height);
  rgb = RgbImage(spec.width, spec.height);
  for (size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      rgb.pixels[i * 3 + size_t(c)] = raw[i * size_t(nch) + size_t(nch >= 3 ? c : 0)];
  alpha.clear();
  if (spec.alpha_channel < 0 && nch != 2 && nch != 4) return false;
  const int a = spec.alpha_channel >= 0 ? spec.alpha_channel : nch - 1;
  alpha.resize(n);
  for (size_t i = 0; i < n; ++i) alpha[i] = raw[i * size_t(nch) + size_t(a)];
  return true;
}

DepthImage read_depth(const fs::path& path) {
  auto in = open_input(path);
  const ImageSpec& spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1) fail(path, "depth image has no pixels");
  int channel = -1;
  for (const char* name : {"Z", "ViewLayer.Depth.Z", "RenderLayer.Depth.Z", "Depth.Z"}) {
    channel = spec.channelindex(name);
    if (channel >= 0) break;
  }
  if (channel < 0) {
    if (spec.nchannels != 1)
      fail(path, "no depth channel (Z, ViewLayer.Depth.Z or RenderLayer.Depth.Z) among " +
                     std::to_string(spec.nchannels) + " channels");
    channel = 0;
  }
  DepthImage depth(spec.width, spec.height);
  const bool integer = spec.format.basetype == TypeDesc::UINT16 || spec.format.basetype == TypeDesc::UINT8;
  if (integer) {
    // Keep integer units exact: the caller applies the stated scale.
    std::vector<std::uint16_t> raw(depth.values.size());
    if (!in->read_image(0, 0, channel, channel + 1, TypeDesc::UINT16, raw.data()))
      fail(path, "cannot decode depth: " + in->geterror());
    for (size_t i = 0; i < raw.size(); ++i) depth.values[i] = float(raw[i]);
  } else if (!in->read_image(0, 0, channel, channel + 1, TypeDesc::FLOAT, depth.values.data())) {
    fail(path, "cannot decode depth: " + in->geterror());
  }
  return depth;
}

void write_png(const fs::path& path, const RgbImage& image) {
  ImageSpec spec(image.width, image.height, 3, TypeDesc::UINT8);
  write_image(path, spec, TypeDesc::UINT8, image.pixels.data());
}

void write_png(const fs::path& path, const RgbImage& image, const std::vector<std::uint8_t>& alpha) {
  if (alpha.size() != image.pixels.size() / 3) fail(path, "alpha plane does not match the image size");
  std::vector<std::uint8_t> rgba(alpha.size() * 4);
  for (size_t i = 0; i < alpha.size(); ++i) {
    for (int c = 0; c < 3; ++c) rgba[i * 4 + size_t(c)] = image.pixels[i * 3 + size_t(c)];
    rgba[i * 4 + 3] = alpha[i];
  }
  ImageSpec spec(image.width, image.height, 4, TypeDesc::UINT8);
  spec.alpha_channel = 3;
  write_image(path, spec, TypeDesc::UINT8, rgba.data());
}

void write_depth_exr(const fs::path& path, const DepthImage& depth) {
  ImageSpec spec(depth.width, depth.height, 1, TypeDesc::FLOAT);
  spec.channelnames = {"Z"};
  spec.attribute("compression", "zip");
  write_image(path, spec, TypeDesc::FLOAT, depth.values.data());
}

void write_text_file(const fs::path& path, const std::string& text) {
  write_binary_file(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}

std::vector<std::uint8_t> read_binary_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, fs::exists(path) ? "cannot open file" : "file not found");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail(path, "read error");
  return bytes;
}

void write_binary_file(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  const fs::path tmp = temporary_sibling(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      fail(path, "cannot write file");
    }
  }
  commit(tmp, path);
}

}  // namespace mm::io
