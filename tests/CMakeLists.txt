include(GoogleTest)

# mm_add_test(name sources... LIBS libs...): one GoogleTest binary, each of
# its tests registered with ctest under `labels`.
function(mm_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MM_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  mm_project_warnings(${name})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

mm_add_test(camera_test SOURCES camera_test.cpp LIBS mm_common)
mm_add_test(scene_reprojection_test SOURCES scene_reprojection_test.cpp
  LIBS mm_scene_writer mm_input)
mm_add_test(input_reader_test SOURCES input_reader_test.cpp
  LIBS mm_input mm_imageio nlohmann_json::nlohmann_json)
mm_add_test(metrics_test SOURCES metrics_test.cpp LIBS mm_encoder)
mm_add_test(core_scene_test SOURCES core_scene_test.cpp LIBS mm_encoder mm_decoder mm_scene)
target_include_directories(core_scene_test PRIVATE support)
mm_add_test(decoder_core_test SOURCES decoder_core_test.cpp LIBS mm_decoder)
mm_add_test(bitstream_test SOURCES bitstream_test.cpp LIBS mm_bitstream mm_encoder mm_scene)
target_include_directories(bitstream_test PRIVATE support)
mm_add_test(md5_y4m_test SOURCES md5_y4m_test.cpp LIBS mm_cli_common)
mm_add_test(codec_stream_test SOURCES codec_stream_test.cpp LIBS mm_encoder mm_decoder mm_scene)
target_include_directories(codec_stream_test PRIVATE support)

add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh
  ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(cli_end_to_end PROPERTIES LABELS "unit;cli" TIMEOUT 300)

mm_add_test(conformance_test SOURCES conformance_test.cpp LIBS mm_decoder mm_bitstream mm_cli_common
  LABELS conformance)
target_compile_definitions(conformance_test PRIVATE MM_CONFORMANCE_DIR="${PROJECT_SOURCE_DIR}/conformance")

mm_add_test(stress_test SOURCES stress_test.cpp LIBS mm_encoder mm_decoder mm_scene LABELS stress)
target_include_directories(stress_test PRIVATE support)
