# A parent project that adds fatgraph with add_subdirectory (as FetchContent
# does): configuring it must give the fatgraph:: targets and leave the tools,
# the viewer, the tests, benchmarks, -Werror and install rules off. Configured, not built, by the
# ctest fatgraph_subproject.
cmake_minimum_required(VERSION 3.25)
project(fatgraph_parent LANGUAGES CXX)

add_subdirectory(${FATGRAPH_SOURCE_DIR} fatgraph)

foreach(option FATGRAPH_BUILD_TOOLS FATGRAPH_BUILD_VIEWER FATGRAPH_BUILD_EXAMPLES FATGRAPH_BUILD_TESTS FATGRAPH_BUILD_BENCH FATGRAPH_WERROR
        FATGRAPH_INSTALL)
  if(${option})
    message(FATAL_ERROR "${option} is ${${option}} in a subproject; expected OFF")
  endif()
endforeach()
foreach(target fatgraph::core fatgraph::io fatgraph::runtime fatgraph::offline)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "add_subdirectory(fatgraph) gives no ${target}")
  endif()
endforeach()
foreach(target fatgraph fatgraph-viewer engine_loop fatgraph_core_tests fatgraph_runtime_tests fatgraph_bench_core fatgraph_bench_runtime fatgraph_header_check_core)
  if(TARGET ${target})
    message(FATAL_ERROR "${target} is built in a subproject")
  endif()
endforeach()
# The parent's targets compile the headers as C++20 whatever its default.
foreach(target fatgraph_core fatgraph_io fatgraph_runtime fatgraph_offline)
  get_target_property(features ${target} INTERFACE_COMPILE_FEATURES)
  if(NOT "cxx_std_20" IN_LIST features)
    message(FATAL_ERROR "${target} does not ask its users for C++20")
  endif()
endforeach()
if(CMAKE_BUILD_TYPE)
  message(FATAL_ERROR "fatgraph set the parent's CMAKE_BUILD_TYPE to '${CMAKE_BUILD_TYPE}'")
endif()
message(STATUS "fatgraph as a subproject: libraries only")
