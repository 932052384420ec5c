#include "mmbench_memory.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mmbench_process.h"

namespace mm::bench {
namespace {

// "Maximum resident set size (kbytes): N" from /usr/bin/time -v's report.
long max_rss_kb(const std::string& report_file) {
  std::ifstream in(report_file);
  std::string line;
  const std::string key = "Maximum resident set size (kbytes):";
  while (std::getline(in, line))
    if (const auto at = line.find(key); at != std::string::npos)
      return std::stol(line.substr(at + key.size()));
  return -1;
}

// `args` follow the program's name.
long mmdec_rss_kb(const std::string& mmdec, const std::string& args, const std::string& dir) {
  const std::string report = dir + "/time.txt";
  const std::string cmd =
      "/usr/bin/time -v -o " + quoted(report) + " " + quoted(mmdec) + " " + args + " > /dev/null";
  if (run_command(cmd) != 0) return -1;
  return max_rss_kb(report);
}

}  // namespace

void report_decoder_memory(const Options& options, const FrameSize& size, const std::string& dir) {
  const std::string tools = options.tool_dir + "/";
  const std::string scene = dir + "/scene", stream = dir + "/scene.mmv";
  const int frames = 2 * options.spacing + 1;
  std::printf(
      "\nDecoder peak memory: %s, %s path, %d frames (keyframes every %d), AV1 keyframes (mmenc "
      "defaults)\n",
      size.text().c_str(), options.paths[0].c_str(), frames, options.spacing);
  const std::string render = quoted(tools + "mmscene") + " --path " + quoted(options.paths[0]) +
                             " --frames " + std::to_string(frames) + " --size " + size.text() + " -o " +
                             quoted(scene) + " > /dev/null";
  const std::string encode = quoted(tools + "mmenc") + " " + quoted(scene + "/transforms.json") + " -o " +
                             quoted(stream) + " --keyint " + std::to_string(options.spacing) + " -q";
  if (run_command(render) != 0 || run_command(encode) != 0) {
    std::printf("  could not render or encode with %s (need mmscene and mmenc built)\n", tools.c_str());
    return;
  }
  const std::string mmdec = tools + "mmdec";
  const double frame_mb = double(size.pixels()) * 3 / 1e6;
  const double stream_mb = double(std::filesystem::file_size(stream)) / 1e6;
  std::printf(
      "  one RGB frame: %.2f MB; stream: %.2f MB; mmdec --md5 (decodes every frame, writes only "
      "hashes)\n",
      frame_mb, stream_mb);
  // The process with its libraries loaded and nothing decoded, so what
  // decoding adds can be told apart from the code's own pages.
  const long base_kb = mmdec_rss_kb(mmdec, "--help", dir);
  struct Run {
    const char* what;
    std::string args;
  };
  const std::string s = quoted(stream) + " --md5 -q ";
  for (const Run& run :
       {Run{"mmdec --help (no decoding)", "--help"}, Run{"all frames, --threads 1", s + "--threads 1"},
        Run{"all frames, --threads 2", s + "--threads 2"},
        Run{"keyframe 0 only, --threads 1", s + "--threads 1 --frames 0:0"}}) {
    const long kb = mmdec_rss_kb(mmdec, run.args, dir);
    if (kb < 0 || base_kb < 0) {
      std::printf("  %-30s failed\n", run.what);
      continue;
    }
    const double mb = double(kb) * 1024 / 1e6, added = double(kb - base_kb) * 1024 / 1e6;
    std::printf(
        "  %-30s Maximum resident set size %7.1f MB; above --help: %7.1f MB = %5.1f frames of %s RGB\n",
        run.what, mb, added, added / frame_mb, size.text().c_str());
  }
}

}  // namespace mm::bench
