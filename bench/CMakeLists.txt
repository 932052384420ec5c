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
