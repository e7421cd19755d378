# An engine's view of an installed fatgraph: the run time only. Configured by
# tests/package/package_test.cmake with CGAL, Eigen, libpng, pkg-config and
# nlohmann_json hidden from find_package (CMAKE_DISABLE_FIND_PACKAGE_*), so
# it builds only if COMPONENTS runtime asks for none of them.
cmake_minimum_required(VERSION 3.25)
project(fatgraph_runtime_consumer LANGUAGES CXX)

find_package(fatgraph 0.1 CONFIG REQUIRED COMPONENTS runtime)
foreach(target fatgraph::io fatgraph::offline)
  if(TARGET ${target})
    message(FATAL_ERROR "find_package(fatgraph COMPONENTS runtime) also gave ${target}")
  endif()
endforeach()
# An optional component that was not asked for by name stays unloaded too.
find_package(fatgraph 0.1 CONFIG QUIET OPTIONAL_COMPONENTS nonexistent)
if(fatgraph_nonexistent_FOUND)
  message(FATAL_ERROR "fatgraph reports an unknown component as found")
endif()
message(STATUS "fatgraph ${fatgraph_VERSION} run time from ${fatgraph_DIR}")

add_executable(fatgraph_runtime_consumer main.cpp)
target_link_libraries(fatgraph_runtime_consumer PRIVATE fatgraph::runtime)
