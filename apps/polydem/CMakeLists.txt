find_package(CLI11 REQUIRED)
add_executable(polydem main.cpp run_command.cpp bench_command.cpp analyze_command.cpp progress.cpp)
target_link_libraries(polydem PRIVATE polydem::io polydem::core CLI11::CLI11)
