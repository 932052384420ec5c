# The generator of the conformance suite (run by hand when the format
# changes; the streams it wrote are committed) and its runner, a test.
add_executable(mm_conformance_gen generate.cpp)
target_link_libraries(mm_conformance_gen PRIVATE mm_encoder mm_decoder mm_scene mm_analysis_stream)
mm_project_warnings(mm_conformance_gen)
