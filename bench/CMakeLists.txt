# Benchmarks and reports: programs that print figures, never tests.
add_executable(mm_core_report core_report.cpp)
target_include_directories(mm_core_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(mm_core_report PRIVATE mm_encoder mm_decoder mm_scene)
mm_project_warnings(mm_core_report)

# The RD benchmark runs mmscene, mmenc and mmdec (so it needs the tools) and
# ffmpeg; OpenCV reads the PNGs and draws the plot.
if(MM_BUILD_TOOLS)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  add_executable(mm_rd_bench rd_benchmark.cpp bd_rate.cpp rd_codecs.cpp rd_ffmpeg.cpp rd_frames.cpp
    rd_plot.cpp rd_report.cpp rd_scene.cpp rd_shell.cpp)
  target_link_libraries(mm_rd_bench PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
    nlohmann_json::nlohmann_json CLI11::CLI11)
  mm_project_warnings(mm_rd_bench)
endif()

# mmbench: decode time against error for the codec, a floor pass and its
# peers (the per-pixel Z-buffer warp, OpenCV contrib's rgbd::warpFrame +
# inpaint, ffmpeg minterpolate), goals, decoder memory (runs mmscene, mmenc
# and mmdec, so it needs the tools) and encoder speed.
if(MM_BUILD_TOOLS)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs photo rgbd)
  add_executable(mmbench mmbench.cpp mmbench_codec.cpp mmbench_encoder_speed.cpp mmbench_floor.cpp
    mmbench_memory.cpp mmbench_minterpolate.cpp mmbench_options.cpp mmbench_plot.cpp mmbench_process.cpp
    mmbench_report.cpp mmbench_result.cpp mmbench_stages.cpp mmbench_warpframe.cpp mmbench_zbuffer.cpp)
  target_include_directories(mmbench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(mmbench PRIVATE mm_encoder mm_decoder mm_scene opencv_core opencv_imgproc
    opencv_imgcodecs opencv_photo opencv_rgbd CLI11::CLI11)
  mm_project_warnings(mmbench)
endif()

# Microbenchmarks of the decoder's hot kernels in isolation (Google
# Benchmark): block drawing, hole fill, the merge of the layers.
find_package(benchmark REQUIRED)
add_executable(mm_kernels_bench kernels_bench.cpp)
target_link_libraries(mm_kernels_bench PRIVATE mm_core benchmark::benchmark)
mm_project_warnings(mm_kernels_bench)
