# libFuzzer targets for the files polydem reads. Built only by the
# fuzz preset (clang, POLYDEM_FUZZ=ON): the libraries get -fsanitize=fuzzer-no-link,
# address,undefined from POLYDEM_SANITIZE, the targets link libFuzzer's main.
# ctest --preset fuzz runs each target for POLYDEM_FUZZ_SECONDS over fuzz/corpus/.
set(POLYDEM_FUZZ_SECONDS 60 CACHE STRING "seconds per fuzz target in ctest")

add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE polydem::io polydem::core)

foreach(target config_toml checkpoint snapshot)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE polydem::io polydem::core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set(dictionary "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${target}.dict)
    set(dictionary ${CMAKE_CURRENT_SOURCE_DIR}/${target}.dict)
  endif()
  add_test(NAME fuzz_${target}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz_target.sh $<TARGET_FILE:fuzz_${target}>
            ${POLYDEM_FUZZ_SECONDS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target}
            ${CMAKE_CURRENT_BINARY_DIR}/scratch/${target} ${dictionary})
  set_tests_properties(fuzz_${target} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach()
