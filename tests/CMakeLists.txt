find_package(GTest REQUIRED)
include(GoogleTest)

# Real motion capture lives beside the project, never in it. Tests that need
# it skip (saying so) when it is absent; FATGRAPH_MOCAP_DIR overrides.
set(FATGRAPH_MOCAP_DIR "${PROJECT_SOURCE_DIR}/../shared/mocap" CACHE PATH "Folder of real mocap for tests")

add_executable(fatgraph_core_tests
  core/math_test.cpp
  core/forward_kinematics_test.cpp
  core/body_scale_test.cpp
  core/body_root_test.cpp
  core/worker_pool_test.cpp
  core/atomic_file_test.cpp
  core/hardening_test.cpp
  test_paths.cpp
)
target_include_directories(fatgraph_core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core)
# io only to read the test motion (the library itself does not link it).
target_link_libraries(fatgraph_core_tests PRIVATE fatgraph::core fatgraph::io GTest::gtest GTest::gtest_main
  fatgraph_warnings)
target_compile_definitions(fatgraph_core_tests PRIVATE
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_core_tests DISCOVERY_TIMEOUT 60)

# The file formats: readers, writers, import, character mapping.
add_executable(fatgraph_io_tests
  io/bvh_reader_test.cpp
  io/bvh_writer_test.cpp
  io/resample_test.cpp
  io/up_axis_test.cpp
  io/asf_amc_reader_test.cpp
  io/motion_files_test.cpp
  io/mocap_corpus_test.cpp
  io/malformed_input_test.cpp
  io/character_mapping_test.cpp
  io/mirror_test.cpp
  io/root_bone_test.cpp
  io/scene_reader_test.cpp
  io/scene_container_test.cpp
  io/fbx_writer_test.cpp
  written_motion.cpp
  io/retarget_test.cpp
  io/gltf_writer_test.cpp
  blender_export.cpp
  test_paths.cpp
)
target_include_directories(fatgraph_io_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/io)
# nlohmann_json: the glTF writer's tests read the JSON it writes.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(fatgraph_io_tests PRIVATE fatgraph::io nlohmann_json::nlohmann_json
  GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_io_tests PRIVATE
  FATGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_io_tests DISCOVERY_TIMEOUT 60)

# The authoring library: distance matrix against its reference, DTW.
add_executable(fatgraph_offline_tests
  offline/distance_matrix_test.cpp
  offline/dtw_test.cpp
  offline/synthetic_walk_test.cpp
  offline/graph_builder_test.cpp
  offline/static_root_test.cpp
  offline/project_test.cpp
  offline/project_edit_test.cpp
  offline/compile_test.cpp
  offline/parameterize_test.cpp
  offline/pictures_test.cpp
  offline/kicks_test.cpp
  offline/graph_parts_test.cpp
  offline/registration_curve_test.cpp
  offline/foot_contacts_test.cpp
  offline/performers_test.cpp
  offline/build_test.cpp
  blender_export.cpp
  test_paths.cpp
)
# src/offline for the engine's internal kernel switch (every SIMD path is tested).
target_include_directories(fatgraph_offline_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/runtime ${PROJECT_SOURCE_DIR}/src/offline)
# nlohmann_json: the tests write project files and read reports themselves.
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(fatgraph_offline_tests PRIVATE fatgraph::offline fatgraph_distance_reference Threads::Threads
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_offline_tests PRIVATE
  FATGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_offline_tests DISCOVERY_TIMEOUT 60)

# The run time: asset file, character, blend, crowd. Links offline only to
# compile its test assets (the library itself never includes offline).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(fatgraph_runtime_tests
  runtime/asset_file_test.cpp
  runtime/character_test.cpp
  runtime/two_bone_ik_test.cpp
  runtime/jobs_test.cpp
  runtime/hub_blend_test.cpp
  runtime/hardening_test.cpp
  runtime/allocation_counter.cpp
  test_paths.cpp
)
target_include_directories(fatgraph_runtime_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(fatgraph_runtime_tests PRIVATE fatgraph::runtime fatgraph::offline Eigen3::Eigen
  GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_runtime_tests PRIVATE
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(fatgraph_runtime_tests DISCOVERY_TIMEOUT 60)

find_package(nlohmann_json 3 REQUIRED)
# The command line as a user runs it: exit codes and one-line errors.
add_executable(fatgraph_cli_tests apps/cli_test.cpp apps/cli_runtime_test.cpp apps/cli_demo_test.cpp
  apps/cli_performers_test.cpp apps/cli_quality_test.cpp apps/cli_hardening_test.cpp apps/cli_gltf_test.cpp
  test_paths.cpp)
target_include_directories(fatgraph_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The runtime library crafts damaged assets (issue 20) as a hostile user would.
target_link_libraries(fatgraph_cli_tests PRIVATE fatgraph::runtime nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main fatgraph_warnings)
target_compile_definitions(fatgraph_cli_tests PRIVATE
  FATGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
  FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  FATGRAPH_CLI="$<TARGET_FILE:fatgraph>"
  $<$<BOOL:${FATGRAPH_SANITIZE}>:FATGRAPH_SANITIZED>)
add_dependencies(fatgraph_cli_tests fatgraph)
if(TARGET engine_loop)
  target_compile_definitions(fatgraph_cli_tests PRIVATE FATGRAPH_ENGINE_LOOP="$<TARGET_FILE:engine_loop>")
  add_dependencies(fatgraph_cli_tests engine_loop)
endif()
gtest_discover_tests(fatgraph_cli_tests DISCOVERY_TIMEOUT 60)

add_subdirectory(header_check)

# The run time links no file format (issue 18): core and runtime define no
# reader or writer; they live in fatgraph::io.
add_test(NAME fatgraph_runtime_links_no_parser
  COMMAND sh -c "nm -C --defined-only '$<TARGET_FILE:fatgraph_core>' '$<TARGET_FILE:fatgraph_runtime>' | grep -E 'fg::(parse|read|write|save)_(bvh|asf)' && exit 1 || exit 0")

# `fatgraph --version` prints project(fatgraph VERSION ...).
# No command starts OpenBLAS's thread pool: the CLI does not link it, and
# only `bench distance` opens it at run time (apps/fatgraph/openblas_loader.h).
add_test(NAME fatgraph_cli_links_no_blas
  COMMAND sh -c "ldd '$<TARGET_FILE:fatgraph>' | grep -qi openblas && exit 1 || exit 0")
# No public header names the JSON library or a BLAS (issue 12): the
# installed package carries neither as a dependency.
add_test(NAME fatgraph_public_headers_name_no_json_or_blas
  COMMAND sh -c "grep -rniE 'nlohmann|cblas|openblas' '${PROJECT_SOURCE_DIR}/include' '${PROJECT_BINARY_DIR}/include' && exit 1 || exit 0")
add_test(NAME fatgraph_cli_version COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:fatgraph>
  -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/package/version_test.cmake)

# The package as a user sees it: install into build/tests/package/prefix,
# then build and run tests/package/consumer against it with find_package.
if(FATGRAPH_INSTALL)
  set(consumer_sanitize "")
  if(FATGRAPH_SANITIZE)
    set(consumer_sanitize -fsanitize=address,undefined)
  endif()
  add_test(NAME fatgraph_package COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
    -DRUNTIME_CONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package/runtime_consumer
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSANITIZE=${FATGRAPH_SANITIZE} -DVERSION=${PROJECT_VERSION}
    -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
    -DCONFIG=$<CONFIG> -DSANITIZE_FLAGS=${consumer_sanitize}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.cmake)
  # It builds fatgraph a second time (runtime only): under ASan on two busy
  # cores that alone can take minutes.
  set_tests_properties(fatgraph_package PROPERTIES TIMEOUT 1500)
endif()

# fatgraph under add_subdirectory: libraries only (tests/package/subproject).
add_test(NAME fatgraph_subproject COMMAND ${CMAKE_COMMAND} --fresh
  -S ${CMAKE_CURRENT_SOURCE_DIR}/package/subproject -B ${CMAKE_CURRENT_BINARY_DIR}/subproject
  -G ${CMAKE_GENERATOR} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
  -DFATGRAPH_SOURCE_DIR=${PROJECT_SOURCE_DIR})

# The viewer's logic, and (outside sanitized builds, where Mesa's own
# allocations would be reported) its window under xvfb-run.
if(FATGRAPH_BUILD_VIEWER)
  add_executable(fatgraph_viewer_tests viewer/viewer_test.cpp viewer/param_model_test.cpp viewer/author_model_test.cpp
    viewer/viewer_hardening_test.cpp viewer/viewer_session_test.cpp
    test_paths.cpp)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(STB REQUIRED stb)  # stb_image reads the screenshots back
  target_include_directories(fatgraph_viewer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
  target_include_directories(fatgraph_viewer_tests SYSTEM PRIVATE ${STB_INCLUDE_DIRS})
  target_link_libraries(fatgraph_viewer_tests PRIVATE fatgraph_viewer_model fatgraph::offline
    ${STB_LIBRARIES}
    nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main fatgraph_warnings)
  target_compile_definitions(fatgraph_viewer_tests PRIVATE
    FATGRAPH_MOCAP_DIR="${FATGRAPH_MOCAP_DIR}"
    FATGRAPH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    FATGRAPH_VIEWER="$<TARGET_FILE:fatgraph-viewer>"
    $<$<BOOL:${FATGRAPH_SANITIZE}>:FATGRAPH_SANITIZED>)
  add_dependencies(fatgraph_viewer_tests fatgraph-viewer)
  gtest_discover_tests(fatgraph_viewer_tests DISCOVERY_TIMEOUT 60)
endif()
