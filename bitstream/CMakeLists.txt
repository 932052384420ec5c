# The stream format: syntax, reader, writer and checksums (issue 4).
# No dependencies beyond the C++ standard library.
add_library(mm_bitstream INTERFACE)
target_include_directories(mm_bitstream INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
