#include "mm/bitstream/predicted_keyframe.h"

#include "mm/bitstream/byte_io.h"

namespace mm::bs {

bool read_predicted_keyframe(const std::uint8_t* payload, std::size_t size, PredictedKeyframe& out,
                             std::string& error) {
  if (size < kPredictedHeaderSize) return error = "predicted keyframe: payload is truncated", false;
  ByteReader r(payload, size);
  out.ref_node_id = r.u32();
  for (std::int64_t& v : out.ref_params.m) v = std::int64_t(r.u64());
  for (std::int64_t& v : out.ref_params.e) v = std::int64_t(r.u64());
  out.residual_codec = std::uint8_t(r.u8());
  if (!projective_params_valid(out.ref_params))
    return error = "predicted keyframe: reference params out of range", false;
  if (out.residual_codec > 1)
    return error = "predicted keyframe: unknown residual codec " + std::to_string(out.residual_codec), false;
  out.residual = payload + kPredictedHeaderSize;
  out.residual_size = size - kPredictedHeaderSize;
  return true;
}

std::vector<std::uint8_t> write_predicted_keyframe(std::uint32_t ref_node_id,
                                                   const ProjectiveParams& ref_params,
                                                   std::uint8_t residual_codec,
                                                   const std::vector<std::uint8_t>& residual) {
  ByteWriter w;
  w.u32(ref_node_id);
  for (std::int64_t v : ref_params.m) w.u64(std::uint64_t(v));
  for (std::int64_t v : ref_params.e) w.u64(std::uint64_t(v));
  w.u8(residual_codec);
  w.bytes(residual);
  return w.data();
}

}  // namespace mm::bs
