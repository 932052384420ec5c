# The stream format: syntax, fixed-point rules, container, block-list coding
# and checksums. Depends only on zstd (RFC 8878), which the format cites.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

mm_codec_library(mm_bitstream SOURCES
  src/alpha_mask.cpp
  src/arith_coder.cpp
  src/block_list.cpp
  src/concatenate.cpp
  src/crc32.cpp
  src/frame_params.cpp
  src/node_geometry.cpp
  src/predicted_keyframe.cpp
  src/stream.cpp)
target_include_directories(mm_bitstream_objects PUBLIC include)
target_link_libraries(mm_bitstream_objects PUBLIC PkgConfig::ZSTD)
