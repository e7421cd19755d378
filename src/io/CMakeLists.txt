# The motion file formats: BVH and ASF/AMC readers, the BVH and glTF writers, import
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
  scene_container.cpp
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
  target_sources(fatgraph_io PRIVATE scene_reader.cpp fbx_writer.cpp)
  target_link_libraries(fatgraph_io PRIVATE assimp::assimp)
  set(FATGRAPH_IO_ASSIMP ON PARENT_SCOPE)
else()
  message(STATUS "fatgraph: Assimp not found: FBX, glTF and Collada files will be refused")
  target_sources(fatgraph_io PRIVATE scene_reader_absent.cpp fbx_writer_absent.cpp)
  set(FATGRAPH_IO_ASSIMP OFF PARENT_SCOPE)
endif()

# glTF is written through tinygltf (Debian libtinygltf-dev, which
# scripts/setup installs), compiled into gltf_writer.cpp from its header
# with nlohmann_json's: both are header-only, so the installed static
# library needs neither (their targets are build-time only, and
# TinyGLTF::TinyGLTF, Debian's shared build of it, is not linked). Without
# them the library still builds, and saving a glTF says that this build
# cannot.
find_package(TinyGLTF CONFIG QUIET)
find_package(nlohmann_json 3 QUIET)
if(TinyGLTF_FOUND AND nlohmann_json_FOUND)
  get_target_property(FATGRAPH_TINYGLTF_INCLUDE TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
  target_sources(fatgraph_io PRIVATE gltf_writer.cpp)
  # SYSTEM: our -Werror warnings are for our code, not tinygltf's.
  target_include_directories(fatgraph_io SYSTEM PRIVATE $<BUILD_INTERFACE:${FATGRAPH_TINYGLTF_INCLUDE}>)
  target_link_libraries(fatgraph_io PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  set(FATGRAPH_IO_TINYGLTF ON PARENT_SCOPE)
else()
  message(STATUS "fatgraph: tinygltf or nlohmann_json not found: writing glTF will be refused")
  target_sources(fatgraph_io PRIVATE gltf_writer_absent.cpp)
  set(FATGRAPH_IO_TINYGLTF OFF PARENT_SCOPE)
endif()
# The scene files' container checks read glTF's JSON with nlohmann_json
# where it is found (header-only); without it they check its nesting alone.
if(nlohmann_json_FOUND)
  target_link_libraries(fatgraph_io PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  set_source_files_properties(scene_container.cpp PROPERTIES COMPILE_DEFINITIONS FATGRAPH_IO_JSON=1)
endif()
set_target_properties(fatgraph_io PROPERTIES OUTPUT_NAME fatgraph_io)
