# The decoder library: the stream session (chunks arriving, frame schedule,
# the decoding of a frame on the core process), worker threads, the picture
# pool and the C API. include/ is the public C API, the only header a player
# sees; src/ is private. packaging/ builds libmmdec.so and libmmdec.a from the
# objects of this target, mm_core and mm_bitstream.
mm_codec_library(mm_decoder SOURCES
  src/chunk_input.cpp
  src/frame_schedule.cpp
  src/mmdec_api.cpp
  src/mmdec_stream_api.cpp
  src/motion_extent.cpp
  src/picture_pool.cpp
  src/picture_ref.cpp
  src/stream_decoder.cpp
  src/camera_view.cpp
  src/stream_session.cpp)
target_include_directories(mm_decoder_objects PUBLIC include PRIVATE src)
# mmdec_version() is the project's version.
target_compile_definitions(mm_decoder_objects PRIVATE MMDEC_BUILDING MMDEC_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(mm_decoder_objects PRIVATE mm_core_objects)
target_link_libraries(mm_decoder PRIVATE mm_core)
