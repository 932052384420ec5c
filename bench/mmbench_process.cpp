#include "mmbench_process.h"

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace mm::bench {

int run_command(const std::string& command, std::vector<std::uint8_t>* out) {
  FILE* p = popen(command.c_str(), "r");
  if (!p) return -1;
  std::uint8_t buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, p)) > 0)
    if (out) out->insert(out->end(), buf, buf + got);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write_raw(const std::string& file, const std::vector<const RgbImage*>& frames, bool append) {
  FILE* f = std::fopen(file.c_str(), append ? "ab" : "wb");
  if (!f) throw std::runtime_error("mmbench: cannot write " + file);
  for (const RgbImage* img : frames) std::fwrite(img->pixels.data(), 1, img->pixels.size(), f);
  if (std::fclose(f) != 0) throw std::runtime_error("mmbench: cannot write " + file);
}

std::vector<RgbImage> split_raw(const std::vector<std::uint8_t>& bytes, int width, int height) {
  std::vector<RgbImage> frames;
  const std::size_t frame_bytes = std::size_t(width) * std::size_t(height) * 3;
  for (std::size_t at = 0; at + frame_bytes <= bytes.size(); at += frame_bytes) {
    RgbImage img(width, height);
    std::copy_n(bytes.begin() + std::ptrdiff_t(at), frame_bytes, img.pixels.begin());
    frames.push_back(std::move(img));
  }
  return frames;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "mmbench.XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mmbench: cannot create a temporary directory");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace mm::bench
