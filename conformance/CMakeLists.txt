# The generator of the conformance suite (run by hand when the format
# changes; the streams it wrote are committed) and its runner, a test.
add_executable(mm_conformance_gen generate.cpp)
target_link_libraries(mm_conformance_gen PRIVATE mm_encoder mm_decoder mm_core mm_scene mm_analysis_stream)
# The 2.0 streams fit node geometry with the encoder's own fitter
# (encoder/src) and craft invalid GEOM payloads with the coder's contexts
# (bitstream/src).
target_include_directories(mm_conformance_gen PRIVATE ${PROJECT_SOURCE_DIR}/encoder/src
  ${PROJECT_SOURCE_DIR}/bitstream/src)
mm_project_warnings(mm_conformance_gen)
