# The decoder library: integer arithmetic only. Depends on bitstream/ (and
# zstd), dav1d for AV1 keyframes, and the plain image type. include/ is the
# public C API; src/ is internal (the tools' analysis and tests use it too).
# packaging/ compiles mm_decoder's and mm_bitstream's sources again, with
# hidden symbols, into the installed libmmdec.so and libmmdec.a: a source
# added to either target here is picked up there.
find_package(PkgConfig REQUIRED)
pkg_check_modules(DAV1D REQUIRED IMPORTED_TARGET dav1d)

add_library(mm_decoder STATIC
  src/block_bins.cpp
  src/block_mover.cpp
  src/canvas.cpp
  src/chunk_input.cpp
  src/cpu_features.cpp
  src/frame_schedule.cpp
  src/hole_fill.cpp
  src/hole_patch.cpp
  src/keyframe_decoder.cpp
  src/merge_two.cpp
  src/merge_two_sse41.cpp
  src/mmdec_api.cpp
  src/mmdec_stream_api.cpp
  src/picture_pool.cpp
  src/picture_ref.cpp
  src/stream_decoder.cpp
  src/stream_session.cpp
  src/synthesize.cpp
  src/worker_pool.cpp)
target_include_directories(mm_decoder PUBLIC include src)
# mmdec_version() is the project's version; packaging/ copies these definitions.
target_compile_definitions(mm_decoder PRIVATE MMDEC_BUILDING MMDEC_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(mm_decoder PUBLIC mm_bitstream mm_image Threads::Threads PRIVATE PkgConfig::DAV1D)
set_target_properties(mm_decoder PROPERTIES POSITION_INDEPENDENT_CODE ON)
mm_project_warnings(mm_decoder)
