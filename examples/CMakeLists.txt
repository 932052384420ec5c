# Example programs built on the libraries: each prints its figures and is
# run at a small size by ctest (label "example").
add_executable(mm_soft_shadows soft_shadows/soft_shadows.cpp)
target_link_libraries(mm_soft_shadows PRIVATE mm_encoder mm_decoder mm_bitstream mm_scene mm_imageio
  CLI11::CLI11)
mm_project_warnings(mm_soft_shadows)
