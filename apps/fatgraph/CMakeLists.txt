find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(fatgraph
  main.cpp
  cli_common.cpp
  progress_bar.cpp
  command_bench_build.cpp
  command_info.cpp
  command_convert.cpp
  command_positions.cpp
  command_bench.cpp
  command_distance.cpp
  command_bench_distance.cpp
  command_generate_walk.cpp
  command_build.cpp
  command_report.cpp
  command_edit.cpp
  command_compile.cpp
  command_synth.cpp
  command_param.cpp
  command_bench_runtime.cpp
  command_demo.cpp
  command_bench_quality.cpp
  runtime_cost.cpp
  openblas_loader.cpp
)
# `bench quality`'s corpus table, compiled in so the binary runs from anywhere.
set(FATGRAPH_QUALITY_TABLE ${PROJECT_SOURCE_DIR}/bench/quality_corpora.txt)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FATGRAPH_QUALITY_TABLE})
file(READ ${FATGRAPH_QUALITY_TABLE} FATGRAPH_QUALITY_CORPORA)
configure_file(quality_corpora.h.in ${CMAKE_CURRENT_BINARY_DIR}/quality_corpora.h @ONLY)
target_include_directories(fatgraph PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fatgraph PRIVATE fatgraph::core fatgraph::io fatgraph::runtime fatgraph::offline
  fatgraph_distance_reference CLI11::CLI11 nlohmann_json::nlohmann_json
  fatgraph_warnings)

# `fatgraph bench distance` times a same-run OpenBLAS SGEMM as its baseline.
# It opens the library at run time (openblas_loader.h): linked, OpenBLAS
# would start its thread pool in every command. Debian's OpenBLAS: cblas.h
# and the library live under openblas-pthread/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED openblas)
pkg_get_variable(OPENBLAS_LIBDIR openblas libdir)
target_include_directories(fatgraph SYSTEM PRIVATE ${OPENBLAS_INCLUDE_DIRS})
target_compile_definitions(fatgraph PRIVATE
  FATGRAPH_OPENBLAS_LIBRARY="${OPENBLAS_LIBDIR}/libopenblas.so.0")
target_link_libraries(fatgraph PRIVATE ${CMAKE_DL_LIBS} Threads::Threads)
