find_package(CLI11 REQUIRED)
add_executable(polydem main.cpp)
target_link_libraries(polydem PRIVATE polydem::core CLI11::CLI11)
