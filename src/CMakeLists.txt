# Provenance (version/version.hpp): the version and commit live in one generated source,
# rewritten at every build only when `git describe` changes (cmake/PolydemVersion.cmake),
# so that a new commit recompiles one small file and relinks, nothing more.
find_package(Git QUIET)
set(POLYDEM_VERSION_SOURCE ${PROJECT_BINARY_DIR}/generated/version.cpp)
set(polydem_version_command ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DOUTPUT=${POLYDEM_VERSION_SOURCE} -DVERSION=${PROJECT_VERSION} -DGIT=${GIT_EXECUTABLE}
    -P ${PROJECT_SOURCE_DIR}/cmake/PolydemVersion.cmake)
execute_process(COMMAND ${polydem_version_command})  # so that the file exists at configure time
add_custom_target(polydem_version_stamp
  COMMAND ${polydem_version_command}
  BYPRODUCTS ${POLYDEM_VERSION_SOURCE}
  COMMENT "polydem version: git describe"
  VERBATIM)
add_library(polydem_version STATIC ${POLYDEM_VERSION_SOURCE})
add_library(polydem::version ALIAS polydem_version)
add_dependencies(polydem_version polydem_version_stamp)
target_include_directories(polydem_version PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(polydem_version PRIVATE polydem::options)

# One target per layer, each linking only the layers below it (ARCHITECTURE.md, "Layers";
# scripts/check_layers.sh refuses an #include that runs upward):
#   geometry <- broadphase, contact, parallel <- world <- scenario, analysis
#   <- formats (with io's files below it) <- io <- measure <- run; io <- figures
add_library(polydem_geometry
  geometry/convex_polygon.cpp
  geometry/fast_sincos.cpp
  geometry/overlap.cpp
  geometry/overlap_cache.cpp
  geometry/overlap_features.cpp
)
add_library(polydem::geometry ALIAS polydem_geometry)
target_include_directories(polydem_geometry PUBLIC
  ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(polydem_geometry PUBLIC polydem::options)

# The contact law by role (contact_law.hpp, header-only) and its batched evaluation.
add_library(polydem_contact contact/contact_batch.cpp)
add_library(polydem::contact ALIAS polydem_contact)
target_link_libraries(polydem_contact PUBLIC polydem::geometry)

add_library(polydem_broadphase broadphase/candidate_pairs.cpp)
add_library(polydem::broadphase ALIAS polydem_broadphase)
target_link_libraries(polydem_broadphase PUBLIC polydem::geometry)

# The ranks of a run (parallel/communicator): MPI when POLYDEM_MPI, else a world of one.
add_library(polydem_parallel parallel/communicator.cpp)
add_library(polydem::parallel ALIAS polydem_parallel)
target_include_directories(polydem_parallel PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(polydem_parallel PUBLIC polydem::options)
# It goes into the Python module (a shared object) as the other layers do (python/);
# a few calls per step, so -fPIC costs nothing.
set_target_properties(polydem_parallel PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(POLYDEM_MPI)
  target_compile_definitions(polydem_parallel PRIVATE POLYDEM_MPI=1)
  target_link_libraries(polydem_parallel PRIVATE MPI::MPI_CXX)
endif()

add_library(polydem_world
  world/sealed_state.cpp
  world/surface_profile.cpp
  world/thread_pool.cpp
  world/world.cpp
  world/world_bodies.cpp
  world/world_queries.cpp
  world/world_serialization.cpp
  world/world_energy.cpp
  world/world_domain.cpp
  world/world_domain_rebuild.cpp
)
add_library(polydem::world ALIAS polydem_world)
target_link_libraries(polydem_world PUBLIC polydem::broadphase polydem::contact polydem::geometry polydem::parallel)

add_library(polydem_scenario
  scenario/packing.cpp
  scenario/bed.cpp
  scenario/pullout.cpp
  scenario/scenario_run.cpp
  scenario/blow_up.cpp
  scenario/scene.cpp
  scenario/settling.cpp
)
add_library(polydem::scenario ALIAS polydem_scenario)
target_link_libraries(polydem_scenario PUBLIC polydem::world)

# The engine below the file formats, for the tests and tools that want all of it.
add_library(polydem_core INTERFACE)
add_library(polydem::core ALIAS polydem_core)
target_link_libraries(polydem_core INTERFACE polydem::scenario)

# io's atomic files (io/files.hpp): a target of their own, below the output formats,
# which write every file through them, and below the rest of io.
add_library(polydem_files io/files.cpp)
add_library(polydem::files ALIAS polydem_files)
target_include_directories(polydem_files PUBLIC
  ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(polydem_files PUBLIC polydem::options)

# The output formats (formats/column_table.hpp): one column table per record type, and
# the CSV tables, VTK snapshots (zlib) and the LAMMPS data file written from them.
# Above the engine's data types, below the run directory that writes them.
find_package(ZLIB REQUIRED)
add_library(polydem_formats
  formats/column_table.cpp
  formats/csv_table.cpp
  formats/measurement_columns.cpp
  formats/record_columns.cpp
  formats/scene_columns.cpp
  formats/snapshot_files.cpp
  formats/vtk_snapshot.cpp
  formats/lammps_data.cpp
)
add_library(polydem::formats ALIAS polydem_formats)
target_link_libraries(polydem_formats PUBLIC polydem::core polydem::files PRIVATE ZLIB::ZLIB)

# The HDF5 export of a run directory (formats/hdf5_export.hpp): a target of its own so
# that only polydem-export-hdf5 (apps/polydem) links libhdf5, not polydem itself nor the
# tests and tools that link polydem::formats or polydem::io.
# FindHDF5 probes the library's wrapper with a C compile, so C must be enabled.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(polydem_hdf5 formats/hdf5_export.cpp)
add_library(polydem::hdf5 ALIAS polydem_hdf5)
target_link_libraries(polydem_hdf5 PUBLIC polydem::formats PRIVATE polydem::version HDF5::HDF5)

# Configuration (toml++), presets, run directories, summary.json, sweeps, scenes.
find_package(tomlplusplus REQUIRED)
add_library(polydem_io
  io/bed_cache.cpp
  io/bench_bed.cpp
  io/config_toml.cpp
  io/key_table.cpp
  io/presets.cpp
  io/run_directory.cpp
  io/report_html.cpp
  io/scene_keys.cpp
  io/scene_element_reader.cpp
  io/scene_overrides.cpp
  io/scene_reader.cpp
  io/scene_writer.cpp
  io/scene_sources.cpp
  io/scene_output.cpp
  io/summary_json.cpp
  io/sweep.cpp
)
add_library(polydem::io ALIAS polydem_io)
# nlohmann's JSON writes and reads summary.json (io/summary_json); its type is in that header.
find_package(nlohmann_json REQUIRED)
target_link_libraries(polydem_io PUBLIC polydem::core polydem::analysis polydem::formats polydem::files
  polydem::version nlohmann_json::nlohmann_json PRIVATE tomlplusplus::tomlplusplus)

# Read-only analysis of results (force curve phases and fits; later fields, cone angle,
# boxes): plain data in, plain data out, never the engine's internals.
add_library(polydem_analysis
  analysis/force_curve.cpp
  analysis/force_csv.cpp
  analysis/cone_angle.cpp
  analysis/fields.cpp
  analysis/surface_shape.cpp
)
add_library(polydem::analysis ALIAS polydem_analysis)
target_link_libraries(polydem_analysis PUBLIC polydem::world)

# The figures layer (figures/figures.hpp): line plots, grain pictures and force roses as
# PNG, PDF and SVG. Cairo draws, PLplot (extcairo device) draws the lines and fills of plots
# with axes; found with pkg-config as imported targets. Cairo is public: tests read the PNGs
# back with it. GLOBAL so that the imported targets resolve in the folders that link
# polydem::figures. Above io (atomic files, XML escaping), beside run; only the command
# line links it (and the Python module's _figures extension, which calls the command line's
# analyze and report).
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYDEM_CAIRO REQUIRED IMPORTED_TARGET GLOBAL cairo)
pkg_check_modules(POLYDEM_PLPLOT REQUIRED IMPORTED_TARGET GLOBAL plplot)
add_library(polydem_figures
  figures/axes.cpp
  figures/colour_map.cpp
  figures/grain_layout.cpp
  figures/grain_picture.cpp
  figures/legend.cpp
  figures/line_plot.cpp
  figures/plplot_canvas.cpp
  figures/png_text.cpp
  figures/rose_plot.cpp
  figures/surface.cpp
  figures/text.cpp
)
add_library(polydem::figures ALIAS polydem_figures)
target_link_libraries(polydem_figures
  PUBLIC polydem::core PkgConfig::POLYDEM_CAIRO
  PRIVATE polydem::io polydem::version PkgConfig::POLYDEM_PLPLOT)

# The measurements at a driven body's records (measure/record_measurements.hpp): computes
# on triggers over the World, the sampling boxes' and the step fields' tables. Above io
# (its files and CSV reader), below run.
add_library(polydem_measure
  measure/field_steps.cpp
  measure/record_computes.cpp
  measure/record_measurements.cpp
  measure/sampling_boxes.cpp
)
add_library(polydem::measure ALIAS polydem_measure)
target_link_libraries(polydem_measure PUBLIC polydem::io)

# The run layer: one runner for every experiment (the pullout, scenes) with its
# checkpoints, stop signals, blow-up check and messages, the choice of checkpoint on
# resume, and the experiments' jobs. Above io; below the command line.
add_library(polydem_run
  run/checkpoint_choice.cpp
  run/launch.cpp
  run/record_tables.cpp
  run/runner.cpp
  run/scenario_job.cpp
  run/sweep_groups.cpp
  run/sweep_launch.cpp
  run/stop_signal.cpp
  run/run_progress.cpp
)
add_library(polydem::run ALIAS polydem_run)
target_link_libraries(polydem_run PUBLIC polydem::measure polydem::io polydem::version)
