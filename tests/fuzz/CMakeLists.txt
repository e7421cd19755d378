# libFuzzer targets for the readers, the project loader, the .fg loader and
# the synth and viewer scripts. Needs clang:
#   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DFATGRAPH_BUILD_FUZZ=ON
# scripts/fuzz builds and runs them for a fixed time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FATGRAPH_BUILD_FUZZ needs clang (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
foreach(name bvh asf_amc scene)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE fatgraph::io fatgraph_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
add_executable(fuzz_project fuzz_project.cpp)
target_link_libraries(fuzz_project PRIVATE fatgraph::offline fatgraph_warnings)
target_compile_options(fuzz_project PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_project PRIVATE -fsanitize=fuzzer,address,undefined)
# The .fg loader, raw and as crafted assets (issue 20): offline compiles the
# small asset it damages.
add_executable(fuzz_asset fuzz_asset.cpp)
target_link_libraries(fuzz_asset PRIVATE fatgraph::runtime fatgraph::offline fatgraph_warnings)
# The synth and viewer script parsers; the viewer's is compiled in (its model
# library needs the viewer's GL dependencies).
add_executable(fuzz_script fuzz_script.cpp ${PROJECT_SOURCE_DIR}/apps/viewer/viewer_script.cpp)
target_include_directories(fuzz_script PRIVATE ${PROJECT_SOURCE_DIR}/apps/viewer)
target_link_libraries(fuzz_script PRIVATE fatgraph::offline fatgraph_warnings)
foreach(name asset script)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
