find_package(benchmark REQUIRED)

add_executable(bench_overlap bench_overlap.cpp)
target_link_libraries(bench_overlap PRIVATE polydem::core benchmark::benchmark)

add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE polydem::core polydem::io benchmark::benchmark)
# Deposited beds are cached here between runs (override with POLYDEM_BED_CACHE).
target_compile_definitions(bench_step PRIVATE POLYDEM_BENCH_CACHE_DIR="${CMAKE_BINARY_DIR}/bed-cache")
