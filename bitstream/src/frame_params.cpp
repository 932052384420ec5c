#include "mm/bitstream/frame_params.h"

#include "mm/bitstream/arith_coder.h"
#include "mm/bitstream/byte_io.h"

namespace mm::bs {
namespace {

constexpr int kShiftBits = 5;

// One residual context set per coefficient class: a frame codes only 24 or
// 36 residuals, too few to teach twelve context sets anything.
struct ParamContexts {
  SignedContexts residual[kParamClassCount];
};

// The face's endpoints blended at (t, t2), t + t2 <= 65536: between the
// endpoints, so within their bounds (spec.md 4.10.1).
ParamCoefficients blend(const FaceParamState& state, int s, std::uint32_t t, std::uint32_t t2) {
  ParamCoefficients b{};
  const ParamCoefficients* e = state.endpoints[s];
  for (std::size_t c = 0; c < b.size(); ++c) {
    std::int64_t n = (e[1][c] - e[0][c]) * std::int64_t(t);
    if (state.source_count == 3) n += (e[2][c] - e[0][c]) * std::int64_t(t2);
    b[c] = e[0][c] + floor_div(n, 65536);
  }
  return b;
}

std::int64_t step(const std::array<std::uint8_t, 3>& shifts, std::size_t c) {
  return std::int64_t(1) << shifts[std::size_t(param_class(int(c)))];
}

}  // namespace

FaceParamState face_param_state(const Face& face) {
  FaceParamState state;
  state.usable =
      uses_projective_params(face.motion_model) && (face.source_count == 2 || face.source_count == 3);
  state.source_count = face.source_count;
  for (int s = 0; s < 3; ++s)
    for (int j = 0; j < 3; ++j)
      state.endpoints[s][j] = param_coefficients(face.endpoints[std::size_t(s)][std::size_t(j)]);
  return state;
}

FaceParamState face_param_state(const std::uint8_t* payload, std::size_t size) {
  FaceParamState state;
  ByteReader r(payload, size);
  r.u32();  // face_id
  const std::uint32_t sources = r.u8();
  if (!r.ok() || sources < 2 || sources > 3) return state;
  for (std::uint32_t s = 0; s < sources; ++s) r.u32();
  const std::uint32_t motion_model = r.u8();
  r.u8();  // resampling
  r.u8();  // max_block_log2
  if (!r.ok() || !uses_projective_params(std::uint8_t(motion_model))) return state;
  state.source_count = int(sources);
  for (int s = 0; s < state.source_count; ++s)
    for (int j = 0; j < state.source_count; ++j) {
      ProjectiveParams p;
      for (std::int64_t& v : p.m) v = std::int64_t(r.u64());
      for (std::int64_t& v : p.e) v = std::int64_t(r.u64());
      if (!r.ok() || !projective_params_valid(p)) return FaceParamState{};
      state.endpoints[s][j] = param_coefficients(p);
    }
  state.usable = true;
  return state;
}

void predict_frame_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                          ProjectiveParams predicted[3]) {
  for (int s = 0; s < state.source_count; ++s) {
    ParamCoefficients p = blend(state, s, t, t2);
    const ParamCoefficients &d1 = state.deviation[0][s], &d2 = state.deviation[1][s];
    for (std::size_t c = 0; c < p.size(); ++c)
      p[c] += state.history == 0 ? 0 : state.history == 1 ? d1[c] : 2 * d1[c] - d2[c];
    predicted[s] = projective_from(p);
  }
}

void record_frame_params(FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                         const ProjectiveParams* params) {
  for (int s = 0; s < state.source_count; ++s) {
    const ParamCoefficients b = blend(state, s, t, t2), v = param_coefficients(params[s]);
    state.deviation[1][s] = state.deviation[0][s];
    for (std::size_t c = 0; c < b.size(); ++c) state.deviation[0][s][c] = v[c] - b[c];
  }
  if (state.history < 2) ++state.history;
}

bool write_coded_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                        const ProjectiveParams* params, const std::array<std::uint8_t, 3>& shifts,
                        std::vector<std::uint8_t>& payload) {
  if (!state.usable) return false;
  for (std::uint8_t s : shifts)
    if (s > kMaxParamShift) return false;
  ProjectiveParams predicted[3];
  predict_frame_params(state, t, t2, predicted);
  ArithEncoder enc;
  ParamContexts ctx;
  for (std::uint8_t s : shifts) enc.bits(s, kShiftBits);
  for (int s = 0; s < state.source_count; ++s) {
    const ParamCoefficients v = param_coefficients(params[s]), p = param_coefficients(predicted[s]);
    for (std::size_t c = 0; c < v.size(); ++c) {
      const std::int64_t diff = v[c] - p[c], q = step(shifts, c);
      if (diff % q != 0 || diff / q < -kArithMaxSe || diff / q > kArithMaxSe) return false;
      enc.se(ctx.residual[param_class(int(c))], std::int32_t(diff / q));
    }
  }
  payload = enc.finish();
  return true;
}

bool read_coded_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                       const std::uint8_t* data, std::size_t size, ProjectiveParams* params,
                       std::array<std::uint8_t, 3>& shifts, std::string& error) {
  ArithDecoder dec(data, size);
  ParamContexts ctx;
  for (std::uint8_t& s : shifts) s = std::uint8_t(dec.bits(kShiftBits));
  if (!dec.ok()) return error = dec.error(), false;
  for (std::uint8_t s : shifts)
    if (s > kMaxParamShift) return error = "a param step exceeds 2^24", false;
  ProjectiveParams predicted[3];
  predict_frame_params(state, t, t2, predicted);
  // |prediction| < 2^47 and |residual * step| < 2^49: no overflow (4.10.2).
  for (int s = 0; s < state.source_count; ++s) {
    ParamCoefficients v = param_coefficients(predicted[s]);
    for (std::size_t c = 0; c < v.size(); ++c)
      v[c] += dec.se(ctx.residual[param_class(int(c))]) * step(shifts, c);
    if (!dec.ok()) return error = dec.error(), false;
    params[s] = projective_from(v);
    if (!projective_params_valid(params[s])) return error = "a decoded coefficient is out of range", false;
  }
  if (!dec.finish()) return error = dec.error(), false;
  return true;
}

bool quantise_frame_params(const FaceParamState& state, std::uint32_t t, std::uint32_t t2,
                           const ProjectiveParams* exact, const std::array<std::uint8_t, 3>& shifts,
                           ProjectiveParams* coded) {
  const auto keep_exact = [&] {
    for (int s = 0; s < state.source_count; ++s) coded[s] = exact[s];
    return false;
  };
  if (!state.usable) return keep_exact();
  for (std::uint8_t s : shifts)
    if (s > kMaxParamShift) return keep_exact();
  ProjectiveParams predicted[3];
  predict_frame_params(state, t, t2, predicted);
  for (int s = 0; s < state.source_count; ++s) {
    const ParamCoefficients x = param_coefficients(exact[s]);
    ParamCoefficients v = param_coefficients(predicted[s]);
    for (std::size_t c = 0; c < v.size(); ++c) {
      const std::int64_t q = step(shifts, c);
      const std::int64_t r = floor_div(x[c] - v[c] + q / 2, q);  // nearest step, half up
      if (r < -kArithMaxSe || r > kArithMaxSe) return keep_exact();
      v[c] += r * q;
    }
    coded[s] = projective_from(v);
    if (!projective_params_valid(coded[s])) return keep_exact();
  }
  return true;
}

}  // namespace mm::bs
