# The normative decoding process (spec.md 5): block motion and placement,
# bins, layers, merge, hole fill, keyframe decoding and sent pixels. Integer
# arithmetic only. The decoder session drives it; the encoder, tests,
# benchmarks and examples share it on purpose, so what they predict is what
# every decoder draws. Depends on bitstream/, dav1d (AV1 keyframes) and the
# plain image type.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DAV1D REQUIRED IMPORTED_TARGET dav1d)

mm_codec_library(mm_core SOURCES
  src/block_bins.cpp
  src/block_mover.cpp
  src/canvas.cpp
  src/cpu_features.cpp
  src/frame_params.cpp
  src/hole_fill.cpp
  src/hole_patch_decoder.cpp
  src/keyframe_decoder.cpp
  src/merge_two.cpp
  src/merge_two_sse41.cpp
  src/planar_block.cpp
  src/planar_block_sse41.cpp
  src/predicted_keyframe.cpp
  src/synthesize.cpp
  src/worker_pool.cpp)
target_include_directories(mm_core_objects PUBLIC include)
target_link_libraries(mm_core_objects PUBLIC mm_bitstream_objects mm_image Threads::Threads
  PRIVATE PkgConfig::DAV1D)
target_link_libraries(mm_core PUBLIC mm_bitstream)
