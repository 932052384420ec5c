// Coded projective params of frame records (spec.md 3.7.2 and 4.10): in a
// version 2 stream a FRAM may carry its sources' params as arithmetic-coded
// residuals against a prediction instead of 96 raw bytes each. The
// prediction is the face's endpoint params blended at the frame's (t, t2),
// plus the deviation from that blend that the face's earlier frames (in
// stream order) had, extrapolated: a camera path that curves between two
// keyframes curves smoothly, so its deviation does too.
//
// Residuals are multiples of a step per coefficient class (the 2^shift of
// the matrix's linear part, of its last column, of the epipole): the encoder
// picks steps that move no point by more than a small fraction of a pixel.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mm/bitstream/fixed_point.h"
#include "mm/bitstream/syntax.h"

namespace mm::bs {

// Bit 7 of the FRAM's projective_param_count byte: the params are coded.
inline constexpr std::uint8_t kParamsCodedFlag = 0x80;
inline constexpr int kParamClassCount = 3;  // linear m0 m1 m3 m4 m6 m7, shift m2 m5 m8, epipole e0..e2
inline constexpr int kMaxParamShift = 24;
inline constexpr int kParamCoefficients = 12;  // m0..m8, e0..e2

// The class of coefficient c (0..8: m[c], 9..11: e[c - 9]).
inline constexpr int param_class(int c) {
  return c >= 9 ? 2 : (c % 3 == 2 ? 1 : 0);
}
// The 12 coefficients of a parameter set in coefficient order, and back.
using ParamCoefficients = std::array<std::int64_t, kParamCoefficients>;
inline ParamCoefficients param_coefficients(const ProjectiveParams& p) {
  ParamCoefficients a{};
  for (int k = 0; k < 9; ++k) a[std::size_t(k)] = p.m[k];
  for (int k = 0; k < 3; ++k) a[std::size_t(9 + k)] = p.e[k];
  return a;
}
inline ProjectiveParams projective_from(const ParamCoefficients& a) {
  ProjectiveParams p;
  for (int k = 0; k < 9; ++k) p.m[k] = a[std::size_t(k)];
  for (int k = 0; k < 3; ++k) p.e[k] = a[std::size_t(9 + k)];
  return p;
}

// What the coding of one face's frame params depends on: its endpoints and
// the deviations of its last two frames with params (spec.md 4.10.1).
struct FaceParamState {
  bool usable = false;  // the face has projective params (motion_model 1 or 2)
  int source_count = 0;
  ParamCoefficients endpoints[3][3]{};  // [source][view node], as in Face
  int history = 0;                      // 0, 1 or 2 earlier frames
  ParamCoefficients deviation[2][3]{};  // [0]: the latest frame's, [1]: the one before
};

FaceParamState face_param_state(const Face& face);
// From a FACE payload: its header and endpoints only (the block list is not
// read). Not usable when the payload cannot hold them or they are invalid.
FaceParamState face_param_state(const std::uint8_t* payload, std::size_t size);

// The prediction of every source's params for a frame at (t, t2).
void predict_frame_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                          ProjectiveParams predicted[3]);
// After a frame of the face with `params` (one per source) at (t, t2).
void record_frame_params(FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                         const ProjectiveParams* params);

// The arithmetic-coded payload of the frame's params; false when `params`
// are not the prediction plus residuals that are multiples of the steps and
// within the coder's range (the caller then writes them raw).
bool write_coded_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                        const ProjectiveParams* params, const std::array<std::uint8_t, 3>& shifts,
                        std::vector<std::uint8_t>& payload);
// Decodes `size` bytes into state.source_count params and their shifts.
bool read_coded_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                       const std::uint8_t* data, std::size_t size, ProjectiveParams* params,
                       std::array<std::uint8_t, 3>& shifts, std::string& error);

// Encoder side (informative): the params a decoder would read when `exact`
// are coded with `shifts` (each coefficient's residual rounded to its step).
// False when they cannot be coded so; `coded` is then `exact`.
bool quantise_frame_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                           const ProjectiveParams* exact, const std::array<std::uint8_t, 3>& shifts,
                           ProjectiveParams* coded);

}  // namespace mm::bs
