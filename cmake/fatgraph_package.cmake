# The libraries of FATGRAPH_INSTALL_LIBRARIES as a CMake package: install
# rules for them, their public headers and the fatgraph CLI, and the files
# behind find_package(fatgraph CONFIG), which gives fatgraph::<layer>.

# Usage requirements of every exported library, set here so that a library
# added to the list gets them too (and add_subdirectory users as well).
set(FATGRAPH_EXPORT_NAMES)
foreach(lib IN LISTS FATGRAPH_INSTALL_LIBRARIES)
  string(REGEX REPLACE "^fatgraph_" "" name ${lib})
  list(APPEND FATGRAPH_EXPORT_NAMES ${name})
  # The headers are C++20, whatever the consumer's default standard is.
  target_compile_features(${lib} PUBLIC cxx_std_20)
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${name}
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  # A static library's PRIVATE links stay in its exported interface (as
  # LINK_ONLY); our warning flags must not.
  get_target_property(iface ${lib} INTERFACE_LINK_LIBRARIES)
  if("$<LINK_ONLY:fatgraph_warnings>" IN_LIST iface OR "fatgraph_warnings" IN_LIST iface)
    message(FATAL_ERROR "${lib} links fatgraph_warnings: write $<BUILD_INTERFACE:fatgraph_warnings> "
      "so that the installed package does not need it")
  endif()
endforeach()
foreach(lib fatgraph_core fatgraph_io fatgraph_runtime fatgraph_offline)
  if(TARGET ${lib} AND NOT lib IN_LIST FATGRAPH_INSTALL_LIBRARIES)
    message(WARNING "${lib} is not in FATGRAPH_INSTALL_LIBRARIES (CMakeLists.txt): "
      "it is neither installed nor part of find_package(fatgraph)")
  endif()
endforeach()

if(NOT FATGRAPH_INSTALL)
  return()
endif()

include(CMakePackageConfigHelpers)
string(JOIN ", " FATGRAPH_COMPONENTS_TEXT ${FATGRAPH_EXPORT_NAMES})
set(FATGRAPH_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/fatgraph" CACHE STRING
  "Where fatgraphConfig.cmake is installed, relative to the prefix")

# One export set per layer, fatgraph_<layer>Targets.cmake, so that
# find_package(fatgraph COMPONENTS runtime) loads, and finds the
# dependencies of, the run time alone (fatgraphConfig.cmake.in).
foreach(lib name IN ZIP_LISTS FATGRAPH_INSTALL_LIBRARIES FATGRAPH_EXPORT_NAMES)
  install(TARGETS ${lib} EXPORT fatgraph_${name}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT fatgraph_${name}Targets NAMESPACE fatgraph:: FILE fatgraph_${name}Targets.cmake
    DESTINATION ${FATGRAPH_INSTALL_CMAKEDIR})
endforeach()
# Each layer's headers: include/fatgraph/<layer>/ and the ones generated into
# the build tree (fatgraph/core/version.h).
foreach(name IN LISTS FATGRAPH_EXPORT_NAMES)
  foreach(root ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/include)
    if(IS_DIRECTORY ${root}/fatgraph/${name})
      install(DIRECTORY ${root}/fatgraph/${name} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fatgraph
        FILES_MATCHING PATTERN "*.h")
    endif()
  endforeach()
endforeach()

if(TARGET fatgraph)
  install(TARGETS fatgraph RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(BUILD_SHARED_LIBS AND NOT DEFINED CMAKE_INSTALL_RPATH)
    file(RELATIVE_PATH bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
    set_target_properties(fatgraph PROPERTIES INSTALL_RPATH "$ORIGIN/${bin_to_lib}")
  endif()
endif()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/fatgraphConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fatgraphConfig.cmake INSTALL_DESTINATION ${FATGRAPH_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fatgraphConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fatgraphConfig.cmake ${PROJECT_BINARY_DIR}/fatgraphConfigVersion.cmake
  DESTINATION ${FATGRAPH_INSTALL_CMAKEDIR})
