// mmcat: joins closed segments (mmenc --frames A:B) into one stream, in the
// order given, so that a long sequence can be encoded as parallel jobs.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "mm/bitstream/concatenate.h"

int main(int argc, char** argv) {
  CLI::App app{"mmcat: join morph-map segments (mmenc --frames A:B) into one stream, in the order given",
               "mmcat"};
  std::vector<std::string> inputs;
  std::string output;
  bool quiet = false;
  app.add_option("segments", inputs, "Segment streams (.mmv), first frames first")->required();
  app.add_option("-o,--output", output, "Output stream (.mmv); written only when complete")->required();
  app.add_flag("-q,--quiet", quiet, "No summary");
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<std::vector<std::uint8_t>> data;
    std::vector<std::span<const std::uint8_t>> segments;
    for (const std::string& path : inputs) {
      std::error_code ec;
      // Writing over an input would lose it if anything went wrong later.
      if (std::filesystem::exists(output, ec) && std::filesystem::equivalent(path, output, ec)) {
        std::fprintf(stderr, "mmcat: the output %s is also an input\n", output.c_str());
        return 2;
      }
      data.push_back(mm::io::read_binary_file(path));
    }
    for (const auto& d : data) segments.emplace_back(d);
    std::vector<std::uint8_t> joined;
    std::string error;
    std::size_t failed = mm::bs::kNoSegment;
    if (!mm::bs::concatenate_streams(segments, joined, error, failed)) {
      std::fprintf(stderr, "mmcat: %s%s%s\n", failed == mm::bs::kNoSegment ? "" : inputs[failed].c_str(),
                   failed == mm::bs::kNoSegment ? "" : ": ", error.c_str());
      return 1;
    }
    mm::io::write_binary_file(output, joined);
    if (!quiet)
      std::printf("mmcat: %zu segments -> %s: %zu bytes\n", inputs.size(), output.c_str(), joined.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mmcat: %s\n", e.what());
    return 1;
  }
  return 0;
}
