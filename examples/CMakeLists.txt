# Examples that are built and run by the tests. engine_loop links the run
# time alone, as an engine would.
add_executable(engine_loop engine_loop.cpp)
target_link_libraries(engine_loop PRIVATE fatgraph::runtime fatgraph_warnings)
