# ctest fatgraph_cli_version: `fatgraph --version` exits 0 and prints the
# version of project(fatgraph VERSION ...).
#   cmake -DCLI=path/to/fatgraph -DVERSION=x.y.z -P version_test.cmake
execute_process(COMMAND ${CLI} --version RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out STREQUAL "fatgraph ${VERSION}\n")
  message(FATAL_ERROR "fatgraph --version: exit ${rc}, printed '${out}' (stderr '${err}'); "
    "expected 'fatgraph ${VERSION}'")
endif()
message(STATUS "fatgraph --version: ${out}")
