find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(polydem main.cpp run_command.cpp bench_command.cpp analyze_command.cpp
  compare_command.cpp overlay_figures.cpp sweep_command.cpp run_figures.cpp progress.cpp scene_command.cpp
  report_command.cpp export_command.cpp)
target_link_libraries(polydem PRIVATE polydem::run polydem::figures polydem::io polydem::core polydem::version
  polydem::hdf5 CLI11::CLI11 nlohmann_json::nlohmann_json)

include(GNUInstallDirs)
install(TARGETS polydem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
