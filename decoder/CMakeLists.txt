# The decoder library (issue 3 onwards): integer-only, depends on bitstream/ only.
add_library(mm_decoder INTERFACE)
target_link_libraries(mm_decoder INTERFACE mm_bitstream)
