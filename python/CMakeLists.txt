# The Python module polydem: the extension _polydem (python/src) inside the package
# python/polydem, both assembled in the build tree at build/<preset>/python/polydem, so
# that PYTHONPATH=build/<preset>/python (or scripts/python-env.sh) imports it.

# The libraries go into the module, a shared object, as well as into the executables.
# Without semantic interposition the compiler inlines as it does for an executable, so
# -fPIC costs no speed; the bits never depend on it (-ffp-contract=off,
# cmake/PolydemOptions.cmake). Only the libraries change: the executables and tests
# keep their flags.
foreach(library polydem_geometry polydem_contact polydem_broadphase polydem_world polydem_scenario polydem_analysis
        polydem_files polydem_formats polydem_io polydem_measure polydem_version polydem_run polydem_console
        polydem_figures polydem_commands)
  set_target_properties(${library} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${library} PRIVATE -fno-semantic-interposition)
endforeach()

set(POLYDEM_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/polydem)
pybind11_add_module(_polydem
  src/module.cpp
  src/bench_binding.cpp
  src/errors.cpp
  src/run_binding.cpp
  src/scene_binding.cpp
  src/world_arrays.cpp)
target_link_libraries(_polydem PRIVATE polydem::run polydem::io polydem::core polydem::version polydem_console)
set_target_properties(_polydem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${POLYDEM_PYTHON_PACKAGE_DIR})

# Run.analyze() and Run.report(): the command line's own functions, in an extension of
# their own that the package imports only when one is called, so that `import polydem`
# loads neither Cairo nor PLplot.
pybind11_add_module(_figures src/figures_module.cpp)
target_link_libraries(_figures PRIVATE polydem_commands)
set_target_properties(_figures PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${POLYDEM_PYTHON_PACKAGE_DIR})

# The pure-Python part beside the extension, copied at every build (a copy of a few
# small files) so that an edit to python/polydem is seen without reconfiguring.
add_custom_target(polydem_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/polydem ${POLYDEM_PYTHON_PACKAGE_DIR}
  COMMENT "polydem: Python package into ${POLYDEM_PYTHON_PACKAGE_DIR}"
  VERBATIM)
add_dependencies(_polydem polydem_python_package)
add_dependencies(_figures polydem_python_package)

# `cmake --install`: the package in PREFIX/lib/python3/dist-packages, where Debian's
# python3 looks (for PREFIX /usr/local without any PYTHONPATH).
install(TARGETS _polydem _figures LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/polydem)
install(DIRECTORY polydem/ DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages/polydem
        PATTERN __pycache__ EXCLUDE)
