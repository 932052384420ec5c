# The encoder library (issue 3 onwards): GLM camera maths, OpenCV metrics.
add_library(mm_encoder INTERFACE)
target_link_libraries(mm_encoder INTERFACE mm_common mm_bitstream)
