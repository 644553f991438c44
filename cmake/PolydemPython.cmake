# The Python module (python/, docs/python.md): built when pybind11 is found, for the
# interpreter that Debian's numpy and pandas serve. The first python3 on a PATH may be
# another interpreter (pyenv, conda) without them, so Debian's is preferred by path.
# A sanitizer or fuzzing build has no module: an instrumented extension cannot be loaded
# by an uninstrumented interpreter.
if(POLYDEM_SANITIZE OR POLYDEM_FUZZ)
  set(polydem_python_default OFF)
else()
  set(polydem_python_default AUTO)
endif()
set(POLYDEM_PYTHON ${polydem_python_default} CACHE STRING "Build the Python module: AUTO (when pybind11 is found), ON, OFF")
if(EXISTS /usr/bin/python3)
  set(polydem_python_guess /usr/bin/python3)
else()
  find_program(polydem_python_guess python3)
endif()
set(POLYDEM_PYTHON_EXECUTABLE ${polydem_python_guess} CACHE FILEPATH "The interpreter the Python module is built for")

if(POLYDEM_PYTHON)
  set(Python_EXECUTABLE ${POLYDEM_PYTHON_EXECUTABLE})
  set(PYBIND11_FINDPYTHON ON)
  if(POLYDEM_PYTHON STREQUAL "AUTO")
    find_package(pybind11 CONFIG QUIET)
  else()
    find_package(pybind11 CONFIG REQUIRED)
  endif()
  if(pybind11_FOUND)
    set(POLYDEM_PYTHON ON)
    message(STATUS "polydem: Python module for ${Python_EXECUTABLE}")
  else()
    set(POLYDEM_PYTHON OFF)
    message(STATUS "polydem: no Python module (pybind11 not found: apt-get install pybind11-dev)")
  endif()
endif()
