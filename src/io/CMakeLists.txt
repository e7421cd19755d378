# The motion file formats: BVH and ASF/AMC readers, the BVH writer, import
# (units, up axis, resampling) and character mapping. Offline and the tools
# link it; the run time does not (it reads only its own .fg asset).
add_library(fatgraph_io
  text_scanner.cpp
  bvh_reader.cpp
  bvh_writer.cpp
  asf_parser.cpp
  amc_parser.cpp
  asf_amc_reader.cpp
  resample.cpp
  up_axis.cpp
  import.cpp
  joint_map.cpp
  character_mapping.cpp
  motion_files.cpp
  mirror.cpp
  root_bone.cpp
  rest_pose.cpp
)
add_library(fatgraph::io ALIAS fatgraph_io)
target_include_directories(fatgraph_io PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fatgraph_io PUBLIC fatgraph::core PRIVATE $<BUILD_INTERFACE:fatgraph_warnings>)

# FBX, glTF and Collada come through Assimp (Debian libassimp-dev, which
# scripts/setup installs). Without it the library still builds, and reading
# such a file says that this build cannot.
find_package(assimp CONFIG QUIET)
if(assimp_FOUND)
  target_sources(fatgraph_io PRIVATE scene_reader.cpp)
  target_link_libraries(fatgraph_io PRIVATE assimp::assimp)
  set(FATGRAPH_IO_ASSIMP ON PARENT_SCOPE)
else()
  message(STATUS "fatgraph: Assimp not found: FBX, glTF and Collada files will be refused")
  target_sources(fatgraph_io PRIVATE scene_reader_absent.cpp)
  set(FATGRAPH_IO_ASSIMP OFF PARENT_SCOPE)
endif()
set_target_properties(fatgraph_io PROPERTIES OUTPUT_NAME fatgraph_io)
