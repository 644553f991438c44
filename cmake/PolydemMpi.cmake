# POLYDEM_MPI: the domain decomposition over Open MPI (src/parallel, world's
# domain_decomposition). On by default where find_package(MPI) finds Open MPI (Debian's
# libopenmpi-dev) in the release build; off, with a message, elsewhere. Off, the
# communicator is a world of one and polydem is the single-process program.
set(MPI_DETERMINE_LIBRARY_VERSION TRUE)  # MPI_CXX_LIBRARY_VERSION_STRING names the implementation
find_package(MPI COMPONENTS CXX QUIET)
set(polydem_mpi_default OFF)
if(MPI_CXX_FOUND AND MPI_CXX_LIBRARY_VERSION_STRING MATCHES "Open MPI")
  set(polydem_mpi_default ON)
endif()
# The sanitizer and fuzzing builds check the engine in one process: Open MPI's own
# allocations and threads are not what they are for, so MPI is off there unless asked.
if(POLYDEM_SANITIZE OR POLYDEM_FUZZ)
  set(polydem_mpi_default OFF)
endif()
option(POLYDEM_MPI "Domain decomposition over MPI (mpirun -np R polydem ...)" ${polydem_mpi_default})
if(POLYDEM_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "POLYDEM_MPI is ON but no MPI was found: apt-get install libopenmpi-dev openmpi-bin")
endif()
if(POLYDEM_MPI)
  message(STATUS "polydem: MPI domain decomposition on (${MPI_CXX_LIBRARY_VERSION_STRING})")
  find_program(POLYDEM_MPIEXEC NAMES mpirun mpiexec HINTS ${MPIEXEC_EXECUTABLE})
else()
  message(STATUS "polydem: MPI domain decomposition off (no Open MPI found, a sanitizer or fuzzing "
                 "build, or POLYDEM_MPI=OFF): one process per run")
endif()
