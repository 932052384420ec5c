// Running the external programs mmbench compares against or drives (ffmpeg,
// mmscene, mmenc, mmdec) and moving raw RGB frames to and from them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mm/common/image.h"

namespace mm::bench {

// Runs `command` through the shell; its standard output is appended to
// `out` (if given). Returns the exit status (-1 if it could not start).
int run_command(const std::string& command, std::vector<std::uint8_t>* out = nullptr);

// Appends the frames' RGB bytes to `file` (created when `append` is false).
void write_raw(const std::string& file, const std::vector<const RgbImage*>& frames, bool append = false);

// Splits packed rgb24 bytes into width x height frames (a trailing partial
// frame is dropped).
std::vector<RgbImage> split_raw(const std::vector<std::uint8_t>& bytes, int width, int height);

// Single-quoted for the shell.
std::string quoted(const std::string& s);

// A directory of its own under the system temporary directory, removed by
// the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace mm::bench
