find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # PCA of the parameter samples
find_package(CGAL REQUIRED)                  # Delaunay triangulation of the parameter spaces
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo cairo-svg)  # labelled pictures

add_library(fatgraph_offline
  pose_features.cpp
  distance_matrix.cpp
  distance_tile.cpp
  distance_prefix.cpp
  distance_refine.cpp
  block_buffer.cpp
  pair_products.cpp
  dtw.cpp
  heatmap.cpp
  synthetic_walk.cpp
  graph_builder.cpp
  png_writer.cpp
  frame_ref.cpp
  project_options.cpp
  project_read.cpp
  project_validate.cpp
  project_write.cpp
  strict_json.cpp
  utf8_text.cpp
  project_edit.cpp
  timeline_image.cpp
  cairo_picture.cpp
  compile.cpp
  registration_curve.cpp
  synthesize.cpp
  script_lines.cpp
  motion_quality.cpp
  corpus_quality.cpp
  parameterize.cpp
  parameter_settings.cpp
  parameter_figure.cpp
  parameter_picture.cpp
  fat_edge_stats.cpp
  feet.cpp
  foot_contacts.cpp
  build_profile.cpp
  build.cpp
  graph_parts.cpp
)
add_library(fatgraph::offline ALIAS fatgraph_offline)
target_include_directories(fatgraph_offline PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
# Public: only our own layers; no header names a third-party library (the
# project file's JSON stays in src/offline). nlohmann_json is header-only, so
# BUILD_INTERFACE keeps it out of the exported link interface too and the
# installed package need not find it. The engine uses no BLAS (only the
# benchmarks compare against one) and keeps its threads inside.
target_link_libraries(fatgraph_offline
  PUBLIC fatgraph::core fatgraph::io fatgraph::runtime
  PRIVATE Threads::Threads PNG::PNG Eigen3::Eigen CGAL::CGAL PkgConfig::CAIRO
  $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:fatgraph_warnings>)
# sqrt without errno lets the per-pair loops vectorise; results are unchanged
# (no fast-math: the arguments are never negative).
set_source_files_properties(distance_matrix.cpp distance_tile.cpp distance_prefix.cpp distance_refine.cpp
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
# The pair-product kernel wants its multiply-adds fused (ISO C++ mode turns
# contraction off by default); FMA only makes the sums more exact.
set_source_files_properties(pair_products.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=fast")
set_target_properties(fatgraph_offline PROPERTIES OUTPUT_NAME fatgraph_offline)

# The distance matrix's per-pair reference, for the tests and `fatgraph bench
# distance` only: its own library, never installed or exported, so that the
# installed headers and fatgraph::offline carry no test code.
add_library(fatgraph_distance_reference STATIC EXCLUDE_FROM_ALL reference/distance_reference.cpp)
target_include_directories(fatgraph_distance_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/reference)
target_link_libraries(fatgraph_distance_reference PUBLIC fatgraph::offline
  PRIVATE $<BUILD_INTERFACE:fatgraph_warnings>)
