# Math, skeleton, motion, forward kinematics and the few file and thread
# helpers every layer shares. No file format: the readers and writers are
# fatgraph::io, which the run time does not link.
add_library(fatgraph_core
  error.cpp
  atomic_file.cpp
  output_guard.cpp
  quat.cpp
  euler.cpp
  skeleton.cpp
  motion.cpp
  forward_kinematics.cpp
  body_scale.cpp
  body_root.cpp
  assert.cpp
  worker_pool.cpp
)
add_library(fatgraph::core ALIAS fatgraph_core)
target_include_directories(fatgraph_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fatgraph_core PRIVATE Threads::Threads $<BUILD_INTERFACE:fatgraph_warnings>)
set_target_properties(fatgraph_core PROPERTIES OUTPUT_NAME fatgraph_core)

# fatgraph/core/version.h, from project(fatgraph VERSION ...) only.
configure_file(version.h.in ${PROJECT_BINARY_DIR}/include/fatgraph/core/version.h @ONLY)
target_include_directories(fatgraph_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)
