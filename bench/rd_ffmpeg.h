// The ffmpeg commands of the RD benchmark that are not encodes: decoding a
// stream to raw rgb24 for rd::sequence_psnr, and ffmpeg's own psnr filter as
// a second opinion.
#pragma once

#include <filesystem>
#include <string>

namespace rd {

// ffmpeg's YUV -> RGB conversion for measuring: with its default flags an
// rgb24 output takes a fast path that does not interpolate chroma and costs
// the peers ~0.9 dB on these scenes (yuv420p round trip 34.3 instead of
// 35.2 dB); these flags give the interpolated conversion ffmpeg itself uses
// for planar RGB, so the peers are measured at their best.
inline constexpr const char* kMeasureSwsFlags = "-sws_flags bicubic+accurate_rnd+full_chroma_int";

// Decodes `stream` (any format ffmpeg reads) to `out` as raw rgb24, every
// decoded frame once (-fps_mode passthrough: no frames dropped or repeated),
// converted with kMeasureSwsFlags. The matrix is ffmpeg's default for the
// stream's tags; the peers' streams are untagged, so it is BT.601 limited
// range, the same matrix ffmpeg used to make their YUV from the PNGs. Throws
// on failure.
void decode_to_rgb24(const std::string& ffmpeg, const std::filesystem::path& stream,
                     const std::filesystem::path& out);

// ffmpeg's psnr filter between `test_input` (ffmpeg input arguments, e.g.
// "-i 'x.265'") and `reference_input` (the PNGs), both converted to planar
// RGB (gbrp) so that its "average" is an RGB PSNR: the filter's overall
// figure is 10 log10(255^2 / mean MSE), the MSE averaged over frames and the
// three (equal-sized) planes, i.e. the same definition as sequence_psnr but
// computed by ffmpeg after its own YUV -> RGB conversion. `test_filter` is
// put before the conversion (e.g. the colour matrix of our Y4M). Frames are
// paired by index (setpts=N), whatever the inputs' time bases. Returns dB.
double ffmpeg_psnr(const std::string& ffmpeg, const std::string& test_input, const std::string& test_filter,
                   const std::string& reference_input);

}  // namespace rd
