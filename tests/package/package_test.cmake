# ctest fatgraph_package: installs the built project into a fresh prefix,
# checks what was installed, then configures, builds and runs
# tests/package/consumer against it with nothing but CMAKE_PREFIX_PATH.
#   cmake -DBUILD_DIR=... -DWORK_DIR=... -DCONSUMER_DIR=... -DVERSION=...
#         -DLIBDIR=... -DGENERATOR=... -DCXX=... -DCONFIG=... [-DSANITIZE_FLAGS=...]
#         -P package_test.cmake
cmake_minimum_required(VERSION 3.25)

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "package test: ${what} failed (${rc}):\n${out}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

string(REPLACE "." "\\." version_re ${VERSION})
set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer)
file(REMOVE_RECURSE ${WORK_DIR})

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} ${config_args})
foreach(file
    bin/fatgraph
    include/fatgraph/core/version.h
    include/fatgraph/core/skeleton.h
    include/fatgraph/offline/project.h
    ${LIBDIR}/cmake/fatgraph/fatgraphConfig.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraphConfigVersion.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraphTargets.cmake)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "package test: the install lacks ${file}")
  endif()
endforeach()
file(GLOB_RECURSE stray LIST_DIRECTORIES false RELATIVE ${prefix}/include ${prefix}/include/*)
list(FILTER stray EXCLUDE REGEX "^fatgraph/(core|runtime|offline)/[a-z0-9_]+\\.h$")
if(stray)
  message(FATAL_ERROR "package test: unexpected files under include/: ${stray}")
endif()

run("installed fatgraph --version" ${prefix}/bin/fatgraph --version)
if(NOT out STREQUAL "fatgraph ${VERSION}\n")
  message(FATAL_ERROR "package test: installed fatgraph --version printed '${out}', not 'fatgraph ${VERSION}'")
endif()

# SameMajorVersion: any 0.x up to this one is accepted, 1.0 is not.
set(CMAKE_SIZEOF_VOID_P 8)
foreach(request_compatible IN ITEMS "0.1;TRUE" "${VERSION};TRUE" "1.0;FALSE" "0.999;FALSE")
  list(GET request_compatible 0 PACKAGE_FIND_VERSION)
  list(GET request_compatible 1 expected)
  string(REPLACE "." ";" parts ${PACKAGE_FIND_VERSION})
  list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)
  unset(PACKAGE_VERSION_COMPATIBLE)
  include(${prefix}/${LIBDIR}/cmake/fatgraph/fatgraphConfigVersion.cmake)
  if((expected AND NOT PACKAGE_VERSION_COMPATIBLE) OR (NOT expected AND PACKAGE_VERSION_COMPATIBLE))
    message(FATAL_ERROR "package test: fatgraph ${PACKAGE_VERSION} asked for as ${PACKAGE_FIND_VERSION}: "
      "compatible is '${PACKAGE_VERSION_COMPATIBLE}', expected ${expected}")
  endif()
endforeach()

set(flags)
if(SANITIZE_FLAGS)
  # The installed libraries are sanitized: so must the consumer's link be.
  set(flags "-DCMAKE_CXX_FLAGS=${SANITIZE_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${SANITIZE_FLAGS}")
  message(STATUS "package test: sanitized build, consumer built with ${SANITIZE_FLAGS}")
endif()
run("configuring the consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${consumer_build} -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF ${flags})
message(STATUS "${out}")
file(STRINGS ${consumer_build}/CMakeCache.txt found_dir REGEX "^fatgraph_DIR:")
if(NOT found_dir STREQUAL "fatgraph_DIR:PATH=${prefix}/${LIBDIR}/cmake/fatgraph")
  message(FATAL_ERROR "package test: the consumer found fatgraph elsewhere: ${found_dir}")
endif()
run("building the consumer" ${CMAKE_COMMAND} --build ${consumer_build} ${config_args})
run("running the consumer" ${consumer_build}/fatgraph_consumer)
message(STATUS "${out}")
if(NOT out MATCHES "^fatgraph ${version_re}: ")
  message(FATAL_ERROR "package test: the consumer printed '${out}'")
endif()
