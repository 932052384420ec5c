# The decoder library: integer arithmetic only, no dependencies beyond
# bitstream/ and the plain image type. Its internal C++ interface (src/) is
# used by the tools, tests and the encoder's analysis; the public C API comes
# with issue 9.
add_library(mm_decoder STATIC
  src/block_mover.cpp
  src/canvas.cpp
  src/hole_fill.cpp
  src/synthesize.cpp)
target_include_directories(mm_decoder PUBLIC src)
target_link_libraries(mm_decoder PUBLIC mm_bitstream mm_image)
mm_project_warnings(mm_decoder)
