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
# The step's threads are its own pool (src/world/thread_pool.hpp), std::thread and
# std::atomic: no OpenMP runtime, and the thread sanitizer sees every synchronisation
# without a runtime-specific tool.
find_package(Threads REQUIRED)
target_link_libraries(polydem_options INTERFACE Threads::Threads)
# The pool's loops can run on oneTBB instead, for the measurement that chose the pool
# (worker-pool.md in bench/results): -DPOLYDEM_THREADING=tbb, with libtbb-dev installed.
set(POLYDEM_THREADING "pool" CACHE STRING "what runs the step's parallel loops: pool or tbb")
set_property(CACHE POLYDEM_THREADING PROPERTY STRINGS pool tbb)
if(POLYDEM_THREADING STREQUAL "tbb")
  find_package(TBB REQUIRED)
  target_link_libraries(polydem_options INTERFACE TBB::tbb)
  target_compile_definitions(polydem_options INTERFACE POLYDEM_THREADING_TBB=1)
elseif(NOT POLYDEM_THREADING STREQUAL "pool")
  message(FATAL_ERROR "POLYDEM_THREADING must be pool or tbb, not '${POLYDEM_THREADING}'")
endif()
if(DEFINED POLYDEM_ENABLE_OPENMP)
  message(WARNING "POLYDEM_ENABLE_OPENMP is ignored: polydem no longer uses OpenMP "
                  "(the step runs on its own thread pool, src/world/thread_pool.hpp)")
  unset(POLYDEM_ENABLE_OPENMP CACHE)  # said once, then gone from old build folders
endif()

# Environment of every test (tests/CMakeLists.txt); empty today.
set(POLYDEM_TEST_ENVIRONMENT "")
if(POLYDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POLYDEM_FUZZ needs clang (libFuzzer); use the fuzz preset")
  endif()
  # The conventional macro of fuzzing builds: checksum mismatches are not fatal there
  # (world/byte_stream.hpp), so that the fuzzer reaches the checks behind them.
  target_compile_definitions(polydem_options INTERFACE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION=1)
endif()
