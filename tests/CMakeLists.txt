find_package(GTest REQUIRED)
include(GoogleTest)

# Real motion capture lives beside the project, never in it. Tests that need
# it skip (saying so) when it is absent; FATGRAPH_MOCAP_DIR overrides.
set(FATGRAPH_MOCAP_DIR "${PROJECT_SOURCE_DIR}/../shared/mocap" CACHE PATH "Folder of real mocap for tests")

add_executable(fatgraph_core_tests
  core/math_test.cpp
  core/forward_kinematics_test.cpp
  core/bvh_reader_test.cpp
  core/bvh_writer_test.cpp
  core/resample_test.cpp
  core/body_scale_test.cpp
  core/body_root_test.cpp
  core/up_axis_test.cpp
  core/asf_amc_reader_test.cpp
  core/mocap_corpus_test.cpp
  core/malformed_input_test.cpp
  test_paths.cpp
)
target_include_directories(fatgraph_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(fatgraph_core_tests PRIVATE fatgraph::core GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_core_tests PRIVATE
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_core_tests DISCOVERY_TIMEOUT 60)

# The authoring library: distance matrix against its reference, DTW.
add_executable(fatgraph_offline_tests
  offline/distance_matrix_test.cpp
  offline/dtw_test.cpp
  offline/synthetic_walk_test.cpp
  offline/graph_builder_test.cpp
  offline/static_root_test.cpp
  offline/project_test.cpp
  test_paths.cpp
)
# src/offline for the engine's internal kernel switch (every SIMD path is tested).
target_include_directories(fatgraph_offline_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/offline)
target_link_libraries(fatgraph_offline_tests PRIVATE fatgraph::offline GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_offline_tests PRIVATE
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_offline_tests DISCOVERY_TIMEOUT 60)

# The command line as a user runs it: exit codes and one-line errors.
add_executable(fatgraph_cli_tests apps/cli_test.cpp test_paths.cpp)
target_include_directories(fatgraph_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fatgraph_cli_tests PRIVATE GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_cli_tests PRIVATE
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  FATGRAPH_CLI="$<TARGET_FILE:fatgraph>")
add_dependencies(fatgraph_cli_tests fatgraph)
gtest_discover_tests(fatgraph_cli_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(header_check)
