# Compile options shared by every polydem target, as an INTERFACE target: no global flags.
add_library(polydem_options INTERFACE)
add_library(polydem::options ALIAS polydem_options)
target_compile_features(polydem_options INTERFACE cxx_std_20)
target_compile_options(polydem_options INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wno-sign-conversion
  # Bit-identical results: no fused multiply-add contraction, never -ffast-math.
  -ffp-contract=off
  # sqrt of a negative number never happens on a valid state; without errno the
  # compiler emits the sqrt instruction instead of a library call. Values are unchanged.
  -fno-math-errno)
if(POLYDEM_WARNINGS_AS_ERRORS)
  target_compile_options(polydem_options INTERFACE -Werror)
endif()
if(POLYDEM_SANITIZE)
  target_compile_options(polydem_options INTERFACE -fsanitize=${POLYDEM_SANITIZE} -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=all)
  target_link_options(polydem_options INTERFACE -fsanitize=${POLYDEM_SANITIZE})
endif()
if(POLYDEM_ENABLE_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(polydem_options INTERFACE OpenMP::OpenMP_CXX)
  target_compile_definitions(polydem_options INTERFACE POLYDEM_HAVE_OPENMP=1)
endif()

# Environment of every test (tests/CMakeLists.txt). The thread sanitizer does not see
# the synchronisation inside an OpenMP runtime; LLVM's runtime (libomp, what clang's
# -fopenmp uses) tells it through its OMPT tool Archer, loaded by OMP_TOOL_LIBRARIES.
# GCC's libgomp has no such tool: with GCC, build the thread sanitizer preset without
# OpenMP (-DPOLYDEM_ENABLE_OPENMP=OFF).
set(POLYDEM_TEST_ENVIRONMENT "")
if(POLYDEM_SANITIZE MATCHES "thread" AND POLYDEM_ENABLE_OPENMP)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "the thread sanitizer understands OpenMP only with clang's libomp and Archer; "
                        "use the tsan preset, or -DPOLYDEM_ENABLE_OPENMP=OFF")
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-resource-dir OUTPUT_VARIABLE polydem_clang_resources
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_library(POLYDEM_ARCHER NAMES archer HINTS "${polydem_clang_resources}/../.." REQUIRED)
  set(POLYDEM_TEST_ENVIRONMENT "OMP_TOOL_LIBRARIES=${POLYDEM_ARCHER}")
  message(STATUS "thread sanitizer with OpenMP: tests load ${POLYDEM_ARCHER}")
endif()
if(POLYDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POLYDEM_FUZZ needs clang (libFuzzer); use the fuzz preset")
  endif()
  # The conventional macro of fuzzing builds: checksum mismatches are not fatal there
  # (world/byte_stream.hpp), so that the fuzzer reaches the checks behind them.
  target_compile_definitions(polydem_options INTERFACE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION=1)
endif()
