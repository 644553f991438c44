cmake_minimum_required(VERSION 3.25)
project(polydem VERSION 0.1.0 DESCRIPTION "2D polygonal discrete element simulator" LANGUAGES CXX)

option(POLYDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POLYDEM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(POLYDEM_SANITIZE "" CACHE STRING "Sanitizers for all polydem targets, e.g. address,undefined")
option(POLYDEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(POLYDEM_FUZZ "Build the libFuzzer targets only (clang; checksums not enforced: never for real files)" OFF)

include(cmake/PolydemOptions.cmake)
include(cmake/PolydemPython.cmake)
include(cmake/PolydemMpi.cmake)

add_subdirectory(src)
if(POLYDEM_FUZZ)
  # A fuzzing build accepts bad checksums: it gets the fuzz targets and nothing that
  # could read a real run directory.
  enable_testing()
  add_subdirectory(fuzz)
  return()
endif()
add_subdirectory(apps/polydem)
if(POLYDEM_PYTHON)
  add_subdirectory(python)
endif()

# `cmake --install build/release --prefix DIR`: bin/polydem and bin/polydem-export-hdf5 (from
# apps/polydem), the examples, and the documentation with the licence (docs/building.md, "Installing").
include(GNUInstallDirs)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/polydem/examples)
install(FILES README.md ARCHITECTURE.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

if(POLYDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POLYDEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
