# The stream format: syntax, fixed-point rules, container, block-list coding
# and checksums. Depends only on zstd (RFC 8878), which the format cites.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_library(mm_bitstream STATIC
  src/alpha_mask.cpp
  src/block_list.cpp
  src/concatenate.cpp
  src/crc32.cpp
  src/stream.cpp)
target_include_directories(mm_bitstream PUBLIC include)
target_link_libraries(mm_bitstream PUBLIC PkgConfig::ZSTD)
set_target_properties(mm_bitstream PROPERTIES POSITION_INDEPENDENT_CODE ON)
mm_project_warnings(mm_bitstream)
