# libFuzzer targets for the readers and the project loader. Needs clang:
#   cmake -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DFATGRAPH_BUILD_FUZZ=ON
# scripts/fuzz builds and runs them for a fixed time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FATGRAPH_BUILD_FUZZ needs clang (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
foreach(name bvh asf_amc)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE fatgraph::core fatgraph_warnings)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
add_executable(fuzz_project fuzz_project.cpp)
target_link_libraries(fuzz_project PRIVATE fatgraph::offline fatgraph_warnings)
target_compile_options(fuzz_project PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_project PRIVATE -fsanitize=fuzzer,address,undefined)
