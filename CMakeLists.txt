cmake_minimum_required(VERSION 3.25)
project(fatgraph VERSION 0.1.0 LANGUAGES CXX)

# Tests, benchmarks, -Werror and the install rules are for fatgraph's own
# build; a project that adds fatgraph with add_subdirectory or FetchContent
# gets the libraries only (and can still turn these on).
# What an engine needs is core and runtime: a C++20 compiler, CMake and the
# thread library. The file formats (io) need nothing more. The authoring
# library (offline) needs Eigen, CGAL, libpng and cairo; the tools, tests,
# benchmarks and viewer need offline.
option(FATGRAPH_BUILD_OFFLINE "Build the authoring library fatgraph::offline (Eigen, CGAL, libpng, cairo)" ON)
option(FATGRAPH_BUILD_TOOLS "Build the fatgraph command line (CLI11, nlohmann_json)" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_BUILD_TESTS "Build the unit and data tests" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_BUILD_EXAMPLES "Build the examples (examples/; run time only)" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_BUILD_VIEWER "Build the interactive viewer (GLFW + ImGui)" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FATGRAPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FATGRAPH_WERROR "Treat warnings in first-party code as errors" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_INSTALL "Generate the install rules and the CMake package" ${PROJECT_IS_TOP_LEVEL})
option(FATGRAPH_ASSERTS "Check documented preconditions (FG_ASSERT); always on in Debug, sanitized and fuzz builds" OFF)

# Everything but the libraries below offline is built on offline: a
# runtime-only configure turns it off, saying so, rather than failing on a
# missing CGAL.
if(NOT FATGRAPH_BUILD_OFFLINE)
  foreach(needs_offline FATGRAPH_BUILD_TOOLS FATGRAPH_BUILD_TESTS FATGRAPH_BUILD_BENCH FATGRAPH_BUILD_VIEWER
          FATGRAPH_BUILD_FUZZ)
    if(${needs_offline})
      message(STATUS "fatgraph: ${needs_offline} needs FATGRAPH_BUILD_OFFLINE; not built")
      set(${needs_offline} OFF)
    endif()
  endforeach()
endif()

# The tests run the command line.
if(FATGRAPH_BUILD_TESTS AND NOT FATGRAPH_BUILD_TOOLS)
  message(STATUS "fatgraph: FATGRAPH_BUILD_TESTS needs FATGRAPH_BUILD_TOOLS; not built")
  set(FATGRAPH_BUILD_TESTS OFF)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)

# ccache when present (scripts/setup installs it): CI builds the same
# sources again in a fresh clone, and scripts/setup and scripts/test set
# CCACHE_BASEDIR and CCACHE_NOHASHDIR so that another checkout's folder
# still hits the cache.
find_program(FATGRAPH_CCACHE ccache)
if(FATGRAPH_CCACHE AND PROJECT_IS_TOP_LEVEL AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FATGRAPH_CCACHE})
endif()

# Warnings for our own targets only; third-party headers come in as SYSTEM.
add_library(fatgraph_warnings INTERFACE)
target_compile_options(fatgraph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports std::string concatenation at -O3 as overlapping memcpy
  # (GCC bug 105651, a false positive).
  target_compile_options(fatgraph_warnings INTERFACE -Wno-restrict)
endif()
if(FATGRAPH_WERROR)
  target_compile_options(fatgraph_warnings INTERFACE -Werror)
endif()

if(FATGRAPH_ASSERTS OR FATGRAPH_SANITIZE OR FATGRAPH_BUILD_FUZZ)
  add_compile_definitions(FATGRAPH_ASSERTS)
else()
  add_compile_definitions($<$<CONFIG:Debug>:FATGRAPH_ASSERTS>)
endif()

if(FATGRAPH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The fuzz targets need the libraries instrumented too: without it libFuzzer
# sees only the harness's own branches (coverage-blind over the readers and
# the loader) and AddressSanitizer checks none of the library code.
if(FATGRAPH_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/runtime)
if(FATGRAPH_BUILD_OFFLINE)
  add_subdirectory(src/offline)
endif()
if(FATGRAPH_BUILD_TOOLS)
  add_subdirectory(apps/fatgraph)
endif()
if(FATGRAPH_BUILD_VIEWER)
  add_subdirectory(apps/viewer)
endif()
if(FATGRAPH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# The libraries that are installed and exported, as fatgraph::<name without
# the fatgraph_ prefix>, together with their headers include/fatgraph/<name>/.
# A new library layer is installed by adding its target here.
set(FATGRAPH_INSTALL_LIBRARIES fatgraph_core fatgraph_io fatgraph_runtime)
if(FATGRAPH_BUILD_OFFLINE)
  list(APPEND FATGRAPH_INSTALL_LIBRARIES fatgraph_offline)
endif()
include(cmake/fatgraph_package.cmake)

if(FATGRAPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FATGRAPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FATGRAPH_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
