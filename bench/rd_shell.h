// Running the external programs the RD benchmark measures (mmscene, mmenc,
// mmdec, ffmpeg) through /bin/sh: quoting, wall-clock timing, and failing
// loudly with the command line that failed.
#pragma once

#include <filesystem>
#include <string>

namespace rd {

// `text` as one /bin/sh word: single-quoted, embedded quotes escaped.
std::string quote(const std::string& text);
inline std::string quote(const std::filesystem::path& p) {
  return quote(p.string());
}

// Runs `command` with the child's stdout sent to our stderr (stdout is kept
// for the benchmark's tables) and returns the wall time in seconds. Throws
// std::runtime_error naming the command if it cannot start, exits non-zero
// or dies from a signal.
double run(const std::string& command);

// Runs `command` and returns everything it wrote to stdout and stderr; throws
// like run() on failure, with the output attached.
std::string run_capture(const std::string& command);

// The directory of the running executable (/proc/self/exe), where the
// project's other programs are built.
std::filesystem::path executable_dir();

}  // namespace rd
