cmake_minimum_required(VERSION 3.25)
project(morphmap VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

# MM_DECODER_ONLY: what a player's packager builds: libmmdec (bitstream,
# core, decoder) and its install rules, needing only a C++ compiler, zstd and
# dav1d. Off: the whole project (encoder, tools, tests, benchmarks).
option(MM_DECODER_ONLY "Build and install only the decoder library libmmdec" OFF)
option(MM_BUILD_TESTS "Build the test suite" ON)
option(MM_BUILD_TOOLS "Build the command-line tools (needs OpenImageIO)" ON)
option(MM_WERROR "Treat warnings in project code as errors" ON)

include(cmake/warnings.cmake)
include(cmake/codec_library.cmake)

# The decoder's layers (bitstream <- core <- decoder) have no heavy
# dependencies; everything above them may use GLM, OpenCV and (tools only)
# OpenImageIO.
find_package(Threads REQUIRED)
add_subdirectory(common)
add_subdirectory(bitstream)
add_subdirectory(core)
add_subdirectory(decoder)
# libmmdec.so / libmmdec.a and their install rules, from the layers' objects.
add_subdirectory(packaging)
if(MM_DECODER_ONLY)
  return()
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
add_subdirectory(scene)
add_subdirectory(encoder)
# Metrics, MD5s, reference renderers: used by the tools, tests and benchmarks.
add_subdirectory(analysis)

if(MM_BUILD_TOOLS)
  find_package(OpenImageIO REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(CLI11 REQUIRED)
  add_subdirectory(tools)
endif()

add_subdirectory(bench)
if(MM_BUILD_TOOLS)
  add_subdirectory(conformance)
  add_subdirectory(examples)
  add_subdirectory(gstreamer)
endif()

if(MM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
