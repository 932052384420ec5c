# GStreamer plugin libgstmmv.so (mmvdemux, mmvdec, a typefinder for .mmv) in
# build/gstreamer: GST_PLUGIN_PATH=build/gstreamer gst-launch-1.0 ... It uses
# only the public C API (libmmdec.so). Built when pkg-config finds GStreamer
# (Debian: libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MM_GST IMPORTED_TARGET gstreamer-1.0 gstreamer-video-1.0 gstreamer-app-1.0)
if(NOT MM_GST_FOUND)
  message(STATUS "GStreamer development files not found: the mmv GStreamer plugin is not built")
  return()
endif()

# The C subset of mm_project_warnings (cmake/warnings.cmake); GStreamer's
# headers are SYSTEM includes, so only this code is checked.
function(mm_gst_target target)
  set_target_properties(${target} PROPERTIES C_STANDARD 11 C_VISIBILITY_PRESET hidden)
  target_include_directories(${target} SYSTEM PRIVATE ${MM_GST_INCLUDE_DIRS})
  target_link_libraries(${target} PRIVATE PkgConfig::MM_GST)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wcast-align -Wformat=2 -Wimplicit-fallthrough $<$<BOOL:${MM_WERROR}>:-Werror>)
endfunction()

add_library(gstmmv MODULE gstmmv.c)
mm_gst_target(gstmmv)
target_link_libraries(gstmmv PRIVATE mmdec_shared)
target_compile_definitions(gstmmv PRIVATE MMV_VERSION="${PROJECT_VERSION}")
set_target_properties(gstmmv PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Seeks an appsink pipeline and checks the frames against conformance MD5s.
add_executable(mmv_gst_seek_check seek_check.c)
mm_gst_target(mmv_gst_seek_check)
set_target_properties(mmv_gst_seek_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(mmv_gst_seek_check gstmmv)

if(MM_BUILD_TESTS)
  enable_testing() # this directory is added before the top level enables testing
  add_test(NAME gstreamer_plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gst_test.sh
    $<TARGET_FILE_DIR:gstmmv> $<TARGET_FILE:mmv_gst_seek_check> ${PROJECT_SOURCE_DIR}/conformance
    ${CMAKE_CURRENT_BINARY_DIR}/test_work)
  set_tests_properties(gstreamer_plugin PROPERTIES LABELS gstreamer TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
