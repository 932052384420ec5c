# The stream format: syntax, fixed-point rules, reader, writer and checksums.
# No dependencies beyond the C++ standard library.
add_library(mm_bitstream INTERFACE)
target_include_directories(mm_bitstream INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
