# The run time: what a game links. core and the standard library only (no
# BLAS, CGAL or JSON), and never an offline header.
add_library(fatgraph_runtime
  asset.cpp
  asset_file.cpp
  blend.cpp
  blend_job.cpp
  forward_kinematics_job.cpp
  pose_kernels.cpp
  character.cpp
  crowd.cpp
  parameter_space.cpp
  two_bone_ik.cpp
)
add_library(fatgraph::runtime ALIAS fatgraph_runtime)
target_include_directories(fatgraph_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(fatgraph_runtime PUBLIC fatgraph::core Threads::Threads PRIVATE $<BUILD_INTERFACE:fatgraph_warnings>)
# sqrt without errno lets the blend loops stay inline and vectorise; its
# arguments are never negative (no fast-math: results stay IEEE).
target_compile_options(fatgraph_runtime PRIVATE -fno-math-errno)
set_target_properties(fatgraph_runtime PROPERTIES OUTPUT_NAME fatgraph_runtime)
