# A project outside this repository that uses the installed package:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> -DMMDEC_EXPECTED_VERSION=<version>
cmake_minimum_required(VERSION 3.16)
project(mmdec_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(mmdec ${MMDEC_EXPECTED_VERSION} REQUIRED)
if(NOT mmdec_VERSION VERSION_EQUAL MMDEC_EXPECTED_VERSION)
  message(FATAL_ERROR "found mmdec ${mmdec_VERSION}, expected ${MMDEC_EXPECTED_VERSION}")
endif()
message(STATUS "mmdec ${mmdec_VERSION} from ${mmdec_DIR}")

foreach(kind shared static)
  add_executable(consumer_${kind} consumer.cpp)
  target_compile_options(consumer_${kind} PRIVATE -Wall -Wextra -Wpedantic -Wconversion -Werror)
endforeach()
target_link_libraries(consumer_shared PRIVATE mmdec::mmdec)
target_link_libraries(consumer_static PRIVATE mmdec::mmdec_static)
