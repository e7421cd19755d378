# fatgraph-viewer: GLFW + OpenGL 3.3 core + Dear ImGui (Debian's libimgui-dev
# ships the GLFW and OpenGL 3 backends inside libimgui.a).
find_package(glfw3 3.3 REQUIRED)
find_package(OpenGL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The viewer's logic without GL (input mapping, camera, scripts, play
# state), so that tests link it without a display.
add_library(fatgraph_viewer_model STATIC view_math.cpp play_model.cpp viewer_script.cpp
  param_model.cpp
  author_model.cpp
  viewer_session.cpp)
target_include_directories(fatgraph_viewer_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fatgraph_viewer_model PUBLIC fatgraph::runtime fatgraph::offline PRIVATE
  fatgraph_warnings)

add_executable(fatgraph-viewer main.cpp viewer_window.cpp renderer.cpp param_view.cpp author_view.cpp)
target_link_libraries(fatgraph-viewer PRIVATE fatgraph_viewer_model fatgraph::offline glfw
  OpenGL::GL PkgConfig::IMGUI CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
  fatgraph_warnings)
install(TARGETS fatgraph-viewer RUNTIME DESTINATION bin)
