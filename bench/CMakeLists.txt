find_package(benchmark REQUIRED)
# bench_distance's baseline is an OpenBLAS SGEMM (cblas.h lives under
# openblas-pthread/ on Debian).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
add_executable(fatgraph_bench_core bench_core.cpp)
target_link_libraries(fatgraph_bench_core PRIVATE fatgraph::io benchmark::benchmark fatgraph_warnings)
target_compile_definitions(fatgraph_bench_core PRIVATE FATGRAPH_MOCAP_DIR="${PROJECT_SOURCE_DIR}/../shared/mocap")

add_executable(fatgraph_bench_distance bench_distance.cpp)
target_link_libraries(fatgraph_bench_distance PRIVATE fatgraph::offline PkgConfig::OPENBLAS benchmark::benchmark
  fatgraph_warnings)
target_compile_definitions(fatgraph_bench_distance PRIVATE FATGRAPH_MOCAP_DIR="${PROJECT_SOURCE_DIR}/../shared/mocap")

add_executable(fatgraph_bench_runtime bench_runtime.cpp)
target_link_libraries(fatgraph_bench_runtime PRIVATE fatgraph::runtime benchmark::benchmark fatgraph_warnings)

add_executable(fatgraph_bench_control bench_control.cpp)
target_link_libraries(fatgraph_bench_control PRIVATE fatgraph::offline benchmark::benchmark fatgraph_warnings)
