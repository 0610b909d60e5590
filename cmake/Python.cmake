# The Python module (python/, docs/python.md): on when pybind11 and Python 3 with NumPy are found.
# Sets NAV4D_WITH_PYTHON. A Python extension is a shared object, so the static module libraries
# it links are compiled position-independent (-fno-semantic-interposition keeps calls between
# their functions as direct as in an executable).
set(NAV4D_WITH_PYTHON OFF)
if(NOT NAV4D_PYTHON)
  return()
endif()
if(NAV4D_SANITIZE)
  message(STATUS "nav4d: Python module off in a sanitizer build (the interpreter is not instrumented)")
  return()
endif()
# Debian's interpreter, where the Debian packages (python3-numpy, python3-pytest) are, ahead of
# any other python3 on PATH (pyenv, conda); -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the nav4d module")
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  message(STATUS "nav4d: Python module off (no Python 3 headers: Debian package python3-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "nav4d: Python module off (pybind11 not found: Debian package pybind11-dev)")
  return()
endif()
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE _nav4d_numpy
                OUTPUT_QUIET ERROR_QUIET)
if(NOT _nav4d_numpy EQUAL 0)
  message(STATUS "nav4d: Python module off (${Python3_EXECUTABLE} has no numpy: Debian package python3-numpy)")
  return()
endif()
set(NAV4D_WITH_PYTHON ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()
# Debian's python3 reads /usr/local/lib/python3.X/dist-packages (and /usr/lib/python3/dist-packages).
set(NAV4D_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the nav4d package, relative to the prefix")
message(STATUS "nav4d: Python module on (${Python3_EXECUTABLE} ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")
