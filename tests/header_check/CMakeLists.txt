# Every public header must compile on its own (include what you use): one
# translation unit per header, containing nothing but that include.
#
# And only with the layers below it (README, "Layout"): a header of core
# compiles with core alone, one of io or runtime with core and itself (the
# run time never sees a file format), one of offline with everything. The source tree's include/ holds every layer, so
# core and runtime are checked against a staging copy of their own headers
# (copied at build time, so edits are seen) and link nothing of ours: an
# offline include in a core header, or an io include in a runtime header,
# fails here. Neither has a third-party
# public dependency today; one that gains one links it below.
set(layers core io runtime offline)
set(core_below "")
set(io_below core)
set(runtime_below core)

foreach(layer IN LISTS layers)
  # Headers of the layer, in the source tree and generated (version.h).
  set(roots ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
  set(headers)
  set(rels)
  foreach(root IN LISTS roots)
    file(GLOB_RECURSE found CONFIGURE_DEPENDS ${root}/fatgraph/${layer}/*.h)
    foreach(header IN LISTS found)
      file(RELATIVE_PATH rel ${root} ${header})
      list(APPEND headers ${header})
      list(APPEND rels ${rel})
    endforeach()
  endforeach()
  set(fatgraph_${layer}_header_files ${headers})
  set(fatgraph_${layer}_header_rels ${rels})
  if(NOT headers)
    continue()  # a layer without headers yet (runtime)
  endif()

  set(stage ${CMAKE_CURRENT_BINARY_DIR}/${layer}/include)
  set(staged)
  set(sources)
  foreach(header rel IN ZIP_LISTS headers rels)
    string(MAKE_C_IDENTIFIER ${rel} id)
    set(src ${CMAKE_CURRENT_BINARY_DIR}/${id}.cpp)
    file(CONFIGURE OUTPUT ${src} CONTENT "#include \"${rel}\"\n")
    list(APPEND sources ${src})
    if(DEFINED ${layer}_below)
      add_custom_command(OUTPUT ${stage}/${rel}
        COMMAND ${CMAKE_COMMAND} -E copy_if_different ${header} ${stage}/${rel}
        DEPENDS ${header} COMMENT "Staging ${rel} for the header check" VERBATIM)
      list(APPEND staged ${stage}/${rel})
    endif()
  endforeach()

  add_library(fatgraph_header_check_${layer} OBJECT ${sources})
  target_link_libraries(fatgraph_header_check_${layer} PRIVATE fatgraph_warnings)
  if(DEFINED ${layer}_below)
    target_sources(fatgraph_header_check_${layer} PRIVATE ${staged})
    target_include_directories(fatgraph_header_check_${layer} PRIVATE ${stage})
    foreach(below IN LISTS ${layer}_below)
      add_dependencies(fatgraph_header_check_${layer} fatgraph_header_check_${below})
      target_include_directories(fatgraph_header_check_${layer} PRIVATE
        ${CMAKE_CURRENT_BINARY_DIR}/${below}/include)
    endforeach()
  else()
    # Offline: everything, through the real targets.
    foreach(lib fatgraph::core fatgraph::io fatgraph::runtime fatgraph::offline)
      if(TARGET ${lib})
        target_link_libraries(fatgraph_header_check_${layer} PRIVATE ${lib})
      endif()
    endforeach()
  endif()
endforeach()

# The check of the check: the core staging root really lacks the offline
# headers, so a core header that included one would fail to compile.
list(GET fatgraph_offline_header_rels 0 offline_header)
add_test(NAME fatgraph_header_check_core_alone
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_CURRENT_BINARY_DIR}/core/include
          -x c++ ${CMAKE_CURRENT_BINARY_DIR}/fatgraph_core_probe.cpp)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fatgraph_core_probe.cpp
  CONTENT "#include \"fatgraph/core/skeleton.h\"\n#include \"${offline_header}\"\n")
string(REPLACE "." "\\." offline_header_re ${offline_header})
set_tests_properties(fatgraph_header_check_core_alone PROPERTIES
  PASS_REGULAR_EXPRESSION "${offline_header_re}(: No such file|' file not found)")

# And the run time's staging root lacks the file formats: a runtime header
# that included an io header would fail to compile.
list(GET fatgraph_io_header_rels 0 io_header)
add_test(NAME fatgraph_header_check_runtime_sees_no_io
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -I${CMAKE_CURRENT_BINARY_DIR}/runtime/include
          -I${CMAKE_CURRENT_BINARY_DIR}/core/include -x c++ ${CMAKE_CURRENT_BINARY_DIR}/fatgraph_runtime_probe.cpp)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fatgraph_runtime_probe.cpp
  CONTENT "#include \"fatgraph/runtime/character.h\"\n#include \"${io_header}\"\n")
string(REPLACE "." "\\." io_header_re ${io_header})
set_tests_properties(fatgraph_header_check_runtime_sees_no_io PROPERTIES
  PASS_REGULAR_EXPRESSION "${io_header_re}(: No such file|' file not found)")
