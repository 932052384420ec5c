# Benchmarks and reports: programs that print figures, never tests. They write
# CSV; plot.py (matplotlib) draws every chart from it.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo rgbd)
add_library(mm_bench_common STATIC bench_common.cpp)
target_compile_definitions(mm_bench_common PRIVATE MM_BENCH_PLOT_PY="${CMAKE_CURRENT_SOURCE_DIR}/plot.py")
target_link_libraries(mm_bench_common PUBLIC mm_analysis)
mm_project_warnings(mm_bench_common)

add_executable(mm_core_report core_report.cpp)
target_include_directories(mm_core_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(mm_core_report PRIVATE mm_bench_common mm_analysis_reference mm_encoder mm_decoder mm_scene
  CLI11::CLI11)
mm_project_warnings(mm_core_report)

# mm_rd_bench and mmbench run mmscene, mmenc and mmdec, so they need the tools.
if(MM_BUILD_TOOLS)
  add_executable(mm_rd_bench rd_bench.cpp rd_measure.cpp rd_report.cpp bd_rate.cpp)
  target_link_libraries(mm_rd_bench PRIVATE mm_bench_common opencv_imgcodecs opencv_imgproc
    nlohmann_json::nlohmann_json CLI11::CLI11)
  mm_project_warnings(mm_rd_bench)

  add_executable(mmbench mmbench.cpp mmbench_measure.cpp mmbench_peers.cpp mmbench_report.cpp)
  target_include_directories(mmbench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(mmbench PRIVATE mm_bench_common mm_analysis_reference mm_encoder mm_decoder mm_scene opencv_photo
    opencv_rgbd CLI11::CLI11)
  mm_project_warnings(mmbench)
endif()

# Issue 19's interactive speed: views of random cameras inside a 2D lattice.
add_executable(mm_view_bench view_bench.cpp mmbench_measure.cpp mmbench_peers.cpp)
target_include_directories(mm_view_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(mm_view_bench PRIVATE mm_bench_common mm_analysis_reference mm_encoder mm_decoder mm_scene
  opencv_photo opencv_rgbd CLI11::CLI11)
mm_project_warnings(mm_view_bench)

# Issue 17's measurement: a keyframe intra, against its synthesised
# prediction as an AV1 reference, and as an AV1-coded prediction error.
add_executable(mm_keyframe_prediction_bench keyframe_prediction_bench.cpp bd_rate.cpp)
target_include_directories(mm_keyframe_prediction_bench PRIVATE ${PROJECT_SOURCE_DIR}/encoder/src)
target_link_libraries(mm_keyframe_prediction_bench PRIVATE mm_encoder mm_decoder mm_scene mm_analysis
  CLI11::CLI11)  # libaom (encoder and decoder) comes with mm_encoder
mm_project_warnings(mm_keyframe_prediction_bench)

# Microbenchmarks of the decoder's hot kernels in isolation (Google
# Benchmark): block drawing, hole fill, the merge of the layers.
find_package(benchmark REQUIRED)
add_executable(mm_kernels_bench kernels_bench.cpp)
target_link_libraries(mm_kernels_bench PRIVATE mm_core benchmark::benchmark)
mm_project_warnings(mm_kernels_bench)

# Bitstream 2.2's corrections at decode time: an intra and a predicted
# keyframe, an in-between with and without its frame residual, against the floor.
add_executable(mm_corrections_bench corrections_bench.cpp mmbench_measure.cpp mmbench_peers.cpp)
target_include_directories(mm_corrections_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(mm_corrections_bench PRIVATE mm_bench_common mm_analysis_reference mm_encoder mm_decoder
  mm_scene opencv_photo opencv_rgbd CLI11::CLI11)
mm_project_warnings(mm_corrections_bench)
