# Analysis: what judges and checks the codec's output but is not part of
# decoding it; bitstream/, core/ and decoder/ never link it.
#   mm_analysis            quality metrics (PSNR, SSIM) and MD5; the encoder
#                          links it for its rate decisions
#   mm_analysis_stream     a stream's per-frame MD5 lines, decoded through the
#                          public C API (conformance, tests, mmdec)
#   mm_analysis_reference  the reference renderers (exact per-pixel
#                          reprojection, the paper's Z-buffer warp) and their
#                          depth-tested splat; they track pixels with the
#                          encoder's correspondence, so they sit above it
add_library(mm_analysis STATIC src/md5.cpp src/metrics.cpp)
target_include_directories(mm_analysis PUBLIC include)
target_link_libraries(mm_analysis PUBLIC mm_image PRIVATE opencv_core opencv_imgproc)
# Position independent: linked into libmmenc.so (encoder/CMakeLists.txt).
set_target_properties(mm_analysis PROPERTIES POSITION_INDEPENDENT_CODE ON)
mm_project_warnings(mm_analysis)

add_library(mm_analysis_stream STATIC src/stream_md5.cpp)
target_link_libraries(mm_analysis_stream PUBLIC mm_analysis mm_decoder)
mm_project_warnings(mm_analysis_stream)

add_library(mm_analysis_reference STATIC src/reference.cpp src/splat.cpp)
target_link_libraries(mm_analysis_reference PUBLIC mm_analysis mm_core mm_encoder)
mm_project_warnings(mm_analysis_reference)
