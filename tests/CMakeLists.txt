find_package(GTest REQUIRED)
include(GoogleTest)

# polydem_add_test(<name> LABEL <label> SOURCES <files...> [LIBS <libs...>]
#                  [ENVIRONMENT <VAR=value...>])
# One executable per test file group, registered with CTest and labelled
# (unit, validation, determinism, regression).
function(polydem_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS;ENVIRONMENT" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE polydem::core GTest::gtest GTest::gtest_main ${ARG_LIBS})
  set(properties LABELS ${ARG_LABEL})
  set(environment ${ARG_ENVIRONMENT} ${POLYDEM_TEST_ENVIRONMENT})
  if(environment)
    list(APPEND properties ENVIRONMENT "${environment}")
  endif()
  gtest_discover_tests(${name} PROPERTIES ${properties} DISCOVERY_TIMEOUT 60)
endfunction()

find_package(Boost REQUIRED)
polydem_add_test(test_geometry LABEL unit
  SOURCES geometry/test_convex_polygon.cpp geometry/test_overlap.cpp geometry/test_overlap_cache.cpp geometry/test_fast_sincos.cpp
  LIBS Boost::headers)

polydem_add_test(test_broadphase LABEL unit SOURCES broadphase/test_candidate_pairs.cpp)
polydem_add_test(test_contact LABEL unit SOURCES contact/test_contact_batch.cpp)
polydem_add_test(test_world LABEL unit SOURCES world/test_serialization.cpp world/test_world.cpp world/test_step_profile.cpp)
# The step's thread pool; no timing asserted, a hang ends at the timeout.
polydem_add_test(test_thread_pool LABEL unit SOURCES world/test_thread_pool.cpp)
polydem_add_test(test_energy_ledger LABEL validation SOURCES world/test_energy_ledger.cpp)
polydem_add_test(test_determinism LABEL determinism SOURCES world/test_determinism.cpp)

# The domain decomposition (label mpi): under mpirun with 2 and 3 ranks against one
# process's steps, and the command line on 1 to 4 ranks. Listed but not run (disabled)
# in a build without MPI.
add_executable(test_domain_decomposition world/test_domain_decomposition.cpp)
target_link_libraries(test_domain_decomposition PRIVATE polydem::core GTest::gtest)
set(polydem_mpirun ${POLYDEM_MPIEXEC} --oversubscribe --allow-run-as-root -np)
if(NOT POLYDEM_MPI)
  set(polydem_mpirun env)  # never run: the tests are disabled
endif()
foreach(ranks 2 3)
  add_test(NAME mpi_domain_np${ranks}
    COMMAND ${polydem_mpirun} ${ranks} $<TARGET_FILE:test_domain_decomposition>)
  set_tests_properties(mpi_domain_np${ranks} PROPERTIES LABELS mpi TIMEOUT 300)
endforeach()
add_test(NAME cli_mpi
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mpi.sh $<TARGET_FILE:polydem> "${POLYDEM_MPIEXEC}"
          ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_mpi PROPERTIES LABELS "cli;mpi" TIMEOUT 600)
if(POLYDEM_TEST_ENVIRONMENT)
  set_tests_properties(cli_mpi PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
endif()
# mpirun's sweep over groups of ranks (--ranks-per-run); a rank killed, and SIGTERM and
# SIGINT to mpirun, mid-run.
foreach(mpi_test mpi_sweep mpi_stop)
  add_test(NAME cli_${mpi_test}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_${mpi_test}.sh $<TARGET_FILE:polydem> "${POLYDEM_MPIEXEC}")
  set_tests_properties(cli_${mpi_test} PROPERTIES LABELS "cli;mpi" TIMEOUT 300)
  if(POLYDEM_TEST_ENVIRONMENT)
    set_tests_properties(cli_${mpi_test} PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
  endif()
endforeach()
if(NOT POLYDEM_MPI)
  set_tests_properties(mpi_domain_np2 mpi_domain_np3 cli_mpi cli_mpi_sweep cli_mpi_stop PROPERTIES DISABLED TRUE)
endif()
polydem_add_test(test_pullout LABEL regression SOURCES scenario/test_pullout.cpp LIBS polydem::measure)
polydem_add_test(test_scene LABEL unit SOURCES scenario/test_scene.cpp scenario/test_scenario_run.cpp io/test_scene_toml.cpp LIBS polydem::io)
# Blow-ups provoked and diagnosed; checkpoints damaged, foreign, resumed with new settings.
polydem_add_test(test_settling LABEL unit SOURCES scenario/test_settling.cpp)
polydem_add_test(test_report_html LABEL unit SOURCES io/test_report_html.cpp LIBS polydem::io)
polydem_add_test(test_robustness LABEL unit SOURCES scenario/test_blow_up.cpp scenario/test_checkpoint_files.cpp LIBS polydem::io)

polydem_add_test(test_validation LABEL validation
  SOURCES validation/test_collision.cpp validation/test_incline.cpp validation/test_force_signs.cpp
          validation/test_conservation.cpp)

# Configuration loader and the polydem command line (figure_pdf: each figure's PDF against
# its PNG, rasterised by poppler).
polydem_add_test(test_config LABEL unit SOURCES config/test_config.cpp LIBS polydem::io)
foreach(cli_test bad_input run_directory resume_after_kill bench settling outputs sweep export report
         force_csv figure_pdf crossmu)
  add_test(NAME cli_${cli_test}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_${cli_test}.sh $<TARGET_FILE:polydem>)
  set_tests_properties(cli_${cli_test} PROPERTIES LABELS cli TIMEOUT 300)
  if(POLYDEM_TEST_ENVIRONMENT)
    set_tests_properties(cli_${cli_test} PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
  endif()
endforeach()

# The key reference docs/configuration.md is what `polydem config --reference` prints.
add_test(NAME config_reference
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_config_reference.sh $<TARGET_FILE:polydem>
          ${PROJECT_SOURCE_DIR}/docs/configuration.md)
set_tests_properties(config_reference PROPERTIES LABELS cli TIMEOUT 120)

# The layers of src/ (scripts/check_layers.sh): the check passes here and refuses an
# upward include in a scratch tree.
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS unit TIMEOUT 60)

# Golden tests (tests/golden/README.md): today's numbers, compared bit for bit; a change
# of bits needs the kEngineRevision bump and the regenerated goldens together.
polydem_add_test(test_golden LABEL regression
  SOURCES world/test_golden_state.cpp contact/test_contact_forces_golden.cpp)
target_include_directories(test_golden PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(test_golden PRIVATE POLYDEM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
add_test(NAME cli_golden_pullout
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_golden_pullout.sh $<TARGET_FILE:polydem>
          ${CMAKE_CURRENT_SOURCE_DIR}/golden ${PROJECT_SOURCE_DIR}/src/world/world.hpp)
set_tests_properties(cli_golden_pullout PROPERTIES LABELS "cli;regression" TIMEOUT 300)
if(POLYDEM_TEST_ENVIRONMENT)
  set_tests_properties(cli_golden_pullout PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
endif()

# Provenance: --version, the version and commit in run.log, run.toml,
# summary.json and the figures; and `cmake --install` into a scratch prefix.
add_test(NAME cli_provenance
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_provenance.sh $<TARGET_FILE:polydem> ${CMAKE_COMMAND}
          ${PROJECT_SOURCE_DIR})
add_test(NAME cli_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_install.sh $<TARGET_FILE:polydem> ${CMAKE_COMMAND}
          ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# scripts/setup.sh waits for apt's lock (stand-ins for apt-get and dpkg-query).
add_test(NAME cli_setup_lock
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_setup_lock.sh $<TARGET_FILE:polydem> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_provenance cli_install cli_setup_lock PROPERTIES LABELS cli TIMEOUT 300)
if(POLYDEM_TEST_ENVIRONMENT)
  set_tests_properties(cli_provenance cli_install PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
endif()

# Scene mode: the examples run and their physics checked from their tables,
# resume, grains from other runs, bad scene files.
add_test(NAME cli_scene
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_scene.sh $<TARGET_FILE:polydem> ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli_scene PROPERTIES LABELS cli TIMEOUT 600)

# ParaView snapshots, read back with VTK (python3-vtk9) by formats/check_vtp.py.
# The binary files' appended section is also decoded by the test itself, with zlib.
find_package(ZLIB REQUIRED)
polydem_add_test(test_vtk LABEL unit SOURCES formats/test_vtk_snapshot.cpp LIBS polydem::formats ZLIB::ZLIB)
target_compile_definitions(test_vtk PRIVATE POLYDEM_CHECK_VTP="${CMAKE_CURRENT_SOURCE_DIR}/formats/check_vtp.py")

# The bed as a LAMMPS data file for the comparison with body/rounded/polygon.
polydem_add_test(test_lammps_data LABEL unit SOURCES formats/test_lammps_data.cpp LIBS polydem::formats)

# The column tables: names against the headers written, and a test table's new column
# in CSV, VTK (read back by formats/check_vtp.py) and HDF5 (read back with libhdf5);
# boxes.csv's and fields/'s rows as they have always been, their HDF5 types from the tables.
find_package(HDF5 REQUIRED COMPONENTS C)
polydem_add_test(test_column_tables LABEL unit
  SOURCES formats/test_column_tables.cpp formats/test_measurement_columns.cpp
  LIBS polydem::formats polydem::hdf5 HDF5::HDF5)
target_compile_definitions(test_column_tables PRIVATE
  POLYDEM_CHECK_VTP="${CMAKE_CURRENT_SOURCE_DIR}/formats/check_vtp.py")

# Force-curve analysis: peak, phases by curvature, linear fit, CSV reader.
polydem_add_test(test_force_curve LABEL unit SOURCES analysis/test_force_curve.cpp LIBS polydem::analysis)

# Local porosity field and sampling-box statistics.
polydem_add_test(test_fields LABEL unit SOURCES analysis/test_fields.cpp LIBS polydem::analysis)

# The free surfaces: backfill below the plate, the heap, the co-moving width at the surface.
polydem_add_test(test_surface_shape LABEL unit SOURCES analysis/test_surface_shape.cpp LIBS polydem::analysis)

# boxes.csv rows, its reader and the few-grain warnings.
polydem_add_test(test_boxes_csv LABEL unit SOURCES measure/test_boxes_csv.cpp measure/test_record_measurements.cpp LIBS polydem::measure)

# summary.json's stable cone angle on synthetic records.
polydem_add_test(test_summary_json LABEL unit SOURCES io/test_summary_json.cpp LIBS polydem::measure)

# The snapshot index: times.csv written and read back, the state files and their steps.
polydem_add_test(test_run_directory LABEL unit SOURCES io/test_run_directory.cpp LIBS polydem::io)

# polydem sweep's grid, --part shares and its table read from summary.json.
polydem_add_test(test_sweep LABEL unit SOURCES io/test_sweep.cpp LIBS polydem::io)

# Cone side angle alpha of the co-moving structure (paper appendix).
polydem_add_test(test_cone_angle LABEL unit SOURCES analysis/test_cone_angle.cpp LIBS polydem::analysis)

# Figures: line plots, grain pictures, force roses, the PNG read back with Cairo, the SVG
# with Boost's XML parser. libpng reads the figures' text chunks back (independently of the
# writer's CRC code); zlib (libpng's own) inflates the PDF's content streams for their
# font sizes.
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYDEM_LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(POLYDEM_ZLIB REQUIRED IMPORTED_TARGET zlib)
polydem_add_test(test_figures LABEL unit SOURCES figures/test_figures.cpp LIBS polydem::figures polydem::version
                 PkgConfig::POLYDEM_LIBPNG PkgConfig::POLYDEM_ZLIB Boost::headers)
# The run's figures as the command line composes them: box locations, common rose scale,
# one colour per box in every figure, phi unwrapped.
polydem_add_test(test_run_figures LABEL unit
  SOURCES app/test_run_figures.cpp ${PROJECT_SOURCE_DIR}/apps/polydem/run_figures.cpp
  LIBS polydem::figures polydem::run polydem::io polydem::analysis)
target_include_directories(test_run_figures PRIVATE ${PROJECT_SOURCE_DIR}/apps/polydem)
# The cross-run figures' statistics: median and min-max across runs, the steady-state mean.
polydem_add_test(test_overlay_figures LABEL unit
  SOURCES app/test_overlay_figures.cpp ${PROJECT_SOURCE_DIR}/apps/polydem/overlay_figures.cpp
          ${PROJECT_SOURCE_DIR}/apps/polydem/run_figures.cpp
  LIBS polydem::figures polydem::run polydem::io polydem::analysis)
target_include_directories(test_overlay_figures PRIVATE ${PROJECT_SOURCE_DIR}/apps/polydem)
# Honest progress: the work model in particle-steps and the smoothed rate, on a recorded
# (synthetic) rate history of the paper preset's shape.
polydem_add_test(test_progress LABEL unit
  SOURCES app/test_progress.cpp ${PROJECT_SOURCE_DIR}/apps/polydem/progress.cpp LIBS polydem::run)
target_include_directories(test_progress PRIVATE ${PROJECT_SOURCE_DIR}/apps/polydem)

# The run layer: the runner against a scripted experiment (the order of its calls, each
# way a run ends), the choice of checkpoint, and the pullout and scene jobs stopped,
# resumed and compared byte for byte with whole runs (each test its own bed cache).
polydem_add_test(test_run LABEL unit
  SOURCES run/test_runner.cpp run/test_checkpoint_choice.cpp run/test_jobs.cpp run/test_sweep_groups.cpp
          LIBS polydem::run)
target_compile_definitions(test_run PRIVATE POLYDEM_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Robustness against faults, corrupted files, blow-ups and hostile input: damaged files
# refused by resume and analyze; signals during writes and a full disk, with a small
# write(2) wrapper preloaded into polydem (tests only); blow-ups provoked and resumed.
add_library(polydem_fault_injection MODULE cli/fault_injection.cpp)
target_link_libraries(polydem_fault_injection PRIVATE ${CMAKE_DL_LIBS})
foreach(cli_test damaged_files faults blow_up)
  add_test(NAME cli_${cli_test}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_${cli_test}.sh $<TARGET_FILE:polydem>
            $<TARGET_FILE:polydem_fault_injection>)
  set_tests_properties(cli_${cli_test} PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77)
  if(POLYDEM_TEST_ENVIRONMENT)
    set_tests_properties(cli_${cli_test} PROPERTIES ENVIRONMENT "${POLYDEM_TEST_ENVIRONMENT}")
  endif()
endforeach()

# The Python module (python/, docs/python.md), tested with pytest against the command
# line's files: one CTest entry per file, so that they run side by side. A build without
# the module (the sanitizer presets: an instrumented extension cannot be loaded by an
# uninstrumented interpreter) reports them skipped.
foreach(python_test runs simulation errors examples docs install figures bench)
  if(POLYDEM_PYTHON)
    add_test(NAME python_${python_test}
      COMMAND ${POLYDEM_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
              ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${python_test}.py)
    # No bytecode written into the source tree.
    set(python_environment PYTHONPATH=${PROJECT_BINARY_DIR}/python POLYDEM_EXE=$<TARGET_FILE:polydem>
        POLYDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR} PYTHONDONTWRITEBYTECODE=1 ${POLYDEM_TEST_ENVIRONMENT})
    set_tests_properties(python_${python_test} PROPERTIES LABELS python TIMEOUT 300
      ENVIRONMENT "${python_environment}")
  else()
    add_test(NAME python_${python_test} COMMAND sh -c "echo 'no Python module in this build'; exit 77")
    set_tests_properties(python_${python_test} PROPERTIES LABELS python SKIP_RETURN_CODE 77)
  endif()
endforeach()
