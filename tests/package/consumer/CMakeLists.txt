# A project that uses an installed fatgraph the way a user's would: nothing
# but find_package (run by tests/package/package_test.cmake with
# CMAKE_PREFIX_PATH set to a fresh install). It sets no C++ standard of its
# own: the imported targets must ask for C++20 themselves.
cmake_minimum_required(VERSION 3.25)
project(fatgraph_consumer LANGUAGES CXX)

find_package(fatgraph 0.1 CONFIG REQUIRED COMPONENTS core runtime offline)
message(STATUS "fatgraph ${fatgraph_VERSION} from ${fatgraph_DIR}")

add_executable(fatgraph_consumer main.cpp)
target_link_libraries(fatgraph_consumer PRIVATE fatgraph::core fatgraph::runtime fatgraph::offline)
target_compile_definitions(fatgraph_consumer PRIVATE FATGRAPH_PACKAGE_VERSION="${fatgraph_VERSION}")
