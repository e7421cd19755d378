# ctest fatgraph_package: installs the built project into a fresh prefix,
# checks what was installed, then configures, builds and runs
# tests/package/consumer against it with nothing but CMAKE_PREFIX_PATH.
# It saves the asset it compiles for the runtime-only consumer below.
# Then the same for tests/package/runtime_consumer, an engine that asks for
# COMPONENTS runtime with the authoring dependencies hidden, and for fatgraph
# itself configured with FATGRAPH_BUILD_OFFLINE=OFF.
#   cmake -DBUILD_DIR=... -DWORK_DIR=... -DCONSUMER_DIR=... -DRUNTIME_CONSUMER_DIR=...
#         -DSOURCE_DIR=... [-DSANITIZE=ON|OFF] -DVERSION=...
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

# The runtime-only consumer against the install at `install_prefix`, built in
# `build_dir` with the authoring packages hidden (`hidden`), on the asset
# the full consumer saved.
function(run_runtime_consumer where install_prefix build_dir)
  run("configuring the runtime-only consumer on ${where}" ${CMAKE_COMMAND} -S ${RUNTIME_CONSUMER_DIR}
    -B ${build_dir} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${CONFIG}
    -DCMAKE_PREFIX_PATH=${install_prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF ${hidden} ${flags})
  message(STATUS "${out}")
  run("building the runtime-only consumer on ${where}" ${CMAKE_COMMAND} --build ${build_dir} ${config_args})
  run("running the runtime-only consumer on ${where}" ${build_dir}/fatgraph_runtime_consumer ${WORK_DIR}/walk.fg)
  message(STATUS "${where}: ${out}")
  if(NOT out MATCHES "^fatgraph ${version_re} run time: ")
    message(FATAL_ERROR "package test: the runtime-only consumer on ${where} printed '${out}'")
  endif()
endfunction()

# A project asking `install_prefix` for `components` must fail at
# find_package with a message matching `expected`.
function(expect_refused name install_prefix components expected)
  file(WRITE ${WORK_DIR}/${name}/CMakeLists.txt "cmake_minimum_required(VERSION 3.25)\nproject(ask LANGUAGES CXX)\n"
    "find_package(fatgraph CONFIG REQUIRED COMPONENTS ${components})\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/${name} -B ${WORK_DIR}/${name}/build
    -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${install_prefix}
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc EQUAL 0 OR NOT out MATCHES "${expected}")
    message(FATAL_ERROR "package test: COMPONENTS ${components} of ${install_prefix} was not refused "
      "with '${expected}' (${rc}):\n${out}")
  endif()
endfunction()

string(REPLACE "." "\\." version_re ${VERSION})
set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer)
set(runtime_consumer_build ${WORK_DIR}/runtime_consumer)
file(REMOVE_RECURSE ${WORK_DIR})

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} ${config_args})
foreach(file
    bin/fatgraph
    include/fatgraph/core/version.h
    include/fatgraph/core/skeleton.h
    include/fatgraph/offline/project.h
    ${LIBDIR}/cmake/fatgraph/fatgraphConfig.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraphConfigVersion.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraph_coreTargets.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraph_ioTargets.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraph_runtimeTargets.cmake
    ${LIBDIR}/cmake/fatgraph/fatgraph_offlineTargets.cmake)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "package test: the install lacks ${file}")
  endif()
endforeach()
file(GLOB_RECURSE stray LIST_DIRECTORIES false RELATIVE ${prefix}/include ${prefix}/include/*)
list(FILTER stray EXCLUDE REGEX "^fatgraph/(core|io|runtime|offline)/[a-z0-9_]+\\.h$")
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
run("running the consumer" ${consumer_build}/fatgraph_consumer ${WORK_DIR}/walk.fg)
message(STATUS "${out}")
if(NOT out MATCHES "^fatgraph ${version_re}: ")
  message(FATAL_ERROR "package test: the consumer printed '${out}'")
endif()

# The run time as an engine takes it: COMPONENTS runtime, with every
# authoring dependency hidden from find_package. It loads the asset the
# consumer above compiled.
set(hidden)
foreach(package CGAL Eigen3 PNG PkgConfig nlohmann_json CLI11)
  list(APPEND hidden -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON)
endforeach()
run_runtime_consumer("the full install" ${prefix} ${runtime_consumer_build})

# fatgraph itself configured for the run time alone (FATGRAPH_BUILD_OFFLINE=OFF)
# with the same packages hidden: it must configure, build and install with a
# C++20 compiler, CMake and the thread library, and the runtime-only
# consumer must build against that install and run.
set(runtime_only_build ${WORK_DIR}/runtime_only)
set(runtime_only_prefix ${WORK_DIR}/runtime_only_prefix)
run("configuring fatgraph with FATGRAPH_BUILD_OFFLINE=OFF" ${CMAKE_COMMAND} -S ${SOURCE_DIR}
  -B ${runtime_only_build} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=${CONFIG}
  -DFATGRAPH_BUILD_OFFLINE=OFF -DFATGRAPH_SANITIZE=${SANITIZE} ${hidden})
foreach(line "FATGRAPH_BUILD_TOOLS needs FATGRAPH_BUILD_OFFLINE" "FATGRAPH_BUILD_TESTS needs FATGRAPH_BUILD_OFFLINE")
  if(NOT out MATCHES "${line}")
    message(FATAL_ERROR "package test: the runtime-only configure did not say '${line}':\n${out}")
  endif()
endforeach()
run("building fatgraph with FATGRAPH_BUILD_OFFLINE=OFF" ${CMAKE_COMMAND} --build ${runtime_only_build}
  --parallel 2 ${config_args})
run("installing the runtime-only build" ${CMAKE_COMMAND} --install ${runtime_only_build}
  --prefix ${runtime_only_prefix} ${config_args})
foreach(file include/fatgraph/offline bin/fatgraph ${LIBDIR}/cmake/fatgraph/fatgraph_offlineTargets.cmake)
  if(EXISTS ${runtime_only_prefix}/${file})
    message(FATAL_ERROR "package test: the runtime-only install has ${file}")
  endif()
endforeach()
run_runtime_consumer("the runtime-only install" ${runtime_only_prefix} ${runtime_only_build}/consumer)
# Asking it for offline names the reason.
expect_refused(ask_offline ${runtime_only_prefix} offline "installed without 'offline'")

# Asking for a component that was not installed, or does not exist, fails
# at find_package, naming it.
expect_refused(ask ${prefix} "runtime nonexistent" "no component 'nonexistent'")
