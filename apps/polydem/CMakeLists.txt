find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# The progress line and messages on the console (progress.hpp), which the Python module
# (python/) shows too.
add_library(polydem_console STATIC progress.cpp)
target_include_directories(polydem_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(polydem_console PUBLIC polydem::run)

# The commands that draw (run and resume with their figures, analyze, report), a library
# that the Python module's figure extension (python/src/figures_module.cpp) links too, so
# that Run.analyze() and Run.report() are these functions and not copies of them.
add_library(polydem_commands STATIC run_command.cpp analyze_command.cpp report_command.cpp
  run_figures.cpp overlay_figures.cpp)
target_include_directories(polydem_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(polydem_commands PUBLIC polydem_console polydem::run polydem::figures polydem::io
  polydem::core polydem::version nlohmann_json::nlohmann_json)

add_executable(polydem main.cpp ranks.cpp bench_command.cpp bench_preset.cpp bench_table.cpp compare_command.cpp
  sweep_command.cpp export_command.cpp)
target_link_libraries(polydem PRIVATE polydem_commands polydem_console polydem::run polydem::figures polydem::io
  polydem::core polydem::version CLI11::CLI11 nlohmann_json::nlohmann_json)

# The HDF5 writer of `polydem export --hdf5`, a program of its own beside polydem (in the
# build tree and installed), which polydem runs from its own folder (export_command.cpp):
# only it links libhdf5, which polydem would otherwise load at every start.
add_executable(polydem-export-hdf5 export_hdf5_main.cpp)
target_link_libraries(polydem-export-hdf5 PRIVATE polydem::hdf5 polydem::io)

include(GNUInstallDirs)
install(TARGETS polydem polydem-export-hdf5 RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
