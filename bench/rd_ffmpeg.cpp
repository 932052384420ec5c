#include "rd_ffmpeg.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "rd_shell.h"

namespace rd {

void decode_to_rgb24(const std::string& ffmpeg, const std::filesystem::path& stream,
                     const std::filesystem::path& out) {
  run(quote(ffmpeg) + " -nostdin -hide_banner -loglevel error -y -i " + quote(stream) +
      " -fps_mode passthrough " + kMeasureSwsFlags + " -f rawvideo -pix_fmt rgb24 " + quote(out));
}

double ffmpeg_psnr(const std::string& ffmpeg, const std::string& test_input, const std::string& test_filter,
                   const std::string& reference_input) {
  const std::string pair = "settb=1/1000,setpts=N";  // frame n at pts n in both inputs
  const std::string graph = "[0:v]" + pair + (test_filter.empty() ? "" : "," + test_filter) +
                            ",format=gbrp[test];[1:v]" + pair + ",format=gbrp[ref];[test][ref]psnr";
  const std::string command = quote(ffmpeg) + " -nostdin -hide_banner -loglevel info " + test_input + " " +
                              reference_input + " -lavfi " + quote(graph) + " -f null -";
  const std::string output = run_capture(command);
  // The summary line: "[Parsed_psnr_6 @ 0x...] PSNR r:.. g:.. b:.. average:30.25 min:.. max:..".
  const std::size_t line = output.rfind("PSNR r:");
  const std::size_t key = line == std::string::npos ? line : output.find("average:", line);
  if (key == std::string::npos)
    throw std::runtime_error("no 'PSNR ... average:' in the output of: " + command + "\n" + output);
  const std::string value = output.substr(key + 8, output.find_first_of(" \n", key) - key - 8);
  if (value == "inf") return std::numeric_limits<double>::infinity();
  try {
    return std::stod(value);
  } catch (const std::exception&) {
    throw std::runtime_error("cannot parse psnr average '" + value + "' from: " + command);
  }
}

}  // namespace rd
