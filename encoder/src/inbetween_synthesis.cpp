#include "inbetween_synthesis.h"

#include "keyframe_chain.h"

namespace mm::enc {

void synthesize_inbetweens(const FrameSource& source, const SequenceSettings& settings,
                           const KeyframePlan& plan, const std::vector<EncodedKeyframe>& coded,
                           const std::vector<bs::NodeGeometry>& geometry, const InbetweenVisitor& visit) {
  if (plan.arcs.empty()) return;
  core::SynthesisScratch scratch;
  core::SynthesisOptions options;
  options.resampling = settings.bilinear ? core::Resampling::bilinear : core::Resampling::nearest;
  RgbImage out;
  DecodedKeyframes keyframes(coded, geometry, source.width, source.height);
  std::vector<RgbImage> decoded(2);
  for (std::size_t k = 0; k + 1 < plan.keys.size(); ++k) {
    for (std::size_t s = 0; s < 2; ++s) decoded[s] = keyframes.get(k + s);
    const RgbImage* sources[2] = {&decoded[0], &decoded[1]};
    const ArcEncoding& arc = plan.arcs[k];
    for (std::size_t f = plan.keys[k] + 1; f < plan.keys[k + 1]; ++f) {
      const std::size_t i = f - plan.keys[k] - 1;
      const auto* exact = bs::uses_projective_params(arc.face.motion_model) ? &arc.projective[i] : nullptr;
      const core::SynthesisStats st = core::synthesize(
          arc.face, sources, core::face_params(arc.face, arc.t[i], exact), options, scratch, out);
      visit(f, out, st, scratch);
    }
  }
}

}  // namespace mm::enc
