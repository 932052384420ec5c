# Benchmarks and reports: programs that print figures, never tests.
add_executable(mm_core_report core_report.cpp)
target_include_directories(mm_core_report PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(mm_core_report PRIVATE mm_encoder mm_decoder mm_scene)
mm_project_warnings(mm_core_report)
