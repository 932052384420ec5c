// libFuzzer target: coded frame params (spec.md 4.10), the parser
// mm::bs::read_coded_params alone, for a face state taken from the input.
// What it accepts must be in range, and must code again: the writer, given
// the decoded params and steps, must produce a payload that decodes to the
// same params, and the encoder's quantiser must keep them as they are (they
// already are the prediction plus multiples of the steps).
//
// Input: byte 0 picks the source count (bit 0: three) and the history (bits
// 1-2, 0..2), bytes 1-4 t and t2 (le16 each, scaled into t + t2 <= 65536),
// then a le32 for every coefficient of the endpoints and the two
// deviations, each scaled to its class's range; the rest is the payload.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "mm/bitstream/frame_params.h"

namespace {

using mm::bs::FaceParamState;
using mm::bs::ProjectiveParams;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

std::int64_t limit_of(int c) {
  const int k = mm::bs::param_class(c);
  return k == 0   ? mm::bs::kMaxProjectiveLinear
         : k == 1 ? mm::bs::kMaxProjectiveShift
                  : mm::bs::kMaxProjectiveEpipole;
}

// A le32 scaled so that its range covers the class's bounds (and a little
// beyond for deviations, which the history may hold).
std::int64_t coefficient(const std::uint8_t*& p, const std::uint8_t* end, int c) {
  if (end - p < 4) return 0;
  const std::int32_t v = std::int32_t(mm::fuzz::le32(p));
  p += 4;
  const std::int64_t scaled = std::int64_t(v) * (limit_of(c) >> 30);
  return std::clamp(scaled, -limit_of(c), limit_of(c));
}

bool same(const ProjectiveParams& a, const ProjectiveParams& b) {
  return std::memcmp(a.m, b.m, sizeof a.m) == 0 && std::memcmp(a.e, b.e, sizeof a.e) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 5) return 0;
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  FaceParamState state;
  state.usable = true;
  state.source_count = (p[0] & 1) ? 3 : 2;
  state.history = std::min((p[0] >> 1) & 3, 2);
  std::uint32_t t = std::uint32_t(p[1] | p[2] << 8), t2 = std::uint32_t(p[3] | p[4] << 8);
  if (state.source_count == 2) t2 = 0;
  if (t + t2 > 65536u) t2 = 65536u - t;
  p += 5;
  for (int s = 0; s < state.source_count; ++s)
    for (int j = 0; j < state.source_count; ++j)
      for (int c = 0; c < mm::bs::kParamCoefficients; ++c)
        state.endpoints[s][j][std::size_t(c)] = coefficient(p, end, c);
  // A deviation is a valid value minus a blend: within twice the bounds.
  for (int h = 0; h < 2; ++h)
    for (int s = 0; s < state.source_count; ++s)
      for (int c = 0; c < mm::bs::kParamCoefficients; ++c)
        state.deviation[h][s][std::size_t(c)] = 2 * coefficient(p, end, c);

  ProjectiveParams params[3];
  std::array<std::uint8_t, 3> shifts{};
  std::string error;
  const mm::fuzz::HeapBytes payload(p, std::size_t(end - p));
  if (!mm::bs::read_coded_params(state, t, t2, payload.data(), payload.size(), params, shifts, error)) {
    if (error.empty()) fail("read_coded_params failed without a message");
    return 0;
  }
  for (int s = 0; s < state.source_count; ++s)
    if (!mm::bs::projective_params_valid(params[s])) fail("read_coded_params accepted params out of range");
  for (std::uint8_t k : shifts)
    if (k > mm::bs::kMaxParamShift) fail("read_coded_params accepted a step above 2^24");

  std::vector<std::uint8_t> again;
  if (!mm::bs::write_coded_params(state, t, t2, params, shifts, again))
    fail("decoded params do not code again with their own steps");
  ProjectiveParams reread[3];
  std::array<std::uint8_t, 3> reshifts{};
  if (!mm::bs::read_coded_params(state, t, t2, again.data(), again.size(), reread, reshifts, error))
    fail("the writer's payload does not decode");
  for (int s = 0; s < state.source_count; ++s)
    if (!same(params[s], reread[s])) fail("the writer's payload decodes to other params");
  if (reshifts != shifts) fail("the writer's payload decodes to other steps");

  ProjectiveParams quantised[3];
  if (!mm::bs::quantise_frame_params(state, t, t2, params, shifts, quantised))
    fail("the quantiser rejects params that are already on their steps");
  for (int s = 0; s < state.source_count; ++s)
    if (!same(params[s], quantised[s])) fail("the quantiser moves params that are already on their steps");
  return 0;
}
