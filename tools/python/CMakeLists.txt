# The Python module `hexdual` (pybind11): built into ${CMAKE_BINARY_DIR}/python (importable
# with PYTHONPATH=build/python) and installed into the interpreter's site-packages.
#
# The interpreter is Debian's /usr/bin/python3 unless HEXDUAL_PYTHON names another: a
# pyenv or venv python first on PATH would otherwise get a module built for its own ABI,
# not for the python3 that has python3-numpy and that users and the tests run.
option(HEXDUAL_BUILD_PYTHON "Build the Python module (needs pybind11-dev and a Python 3 interpreter)" ON)
if(NOT HEXDUAL_BUILD_PYTHON)
  return()
endif()
if(HEXDUAL_SANITIZE)
  # An ASan-instrumented extension cannot be loaded by an uninstrumented interpreter.
  message(STATUS "hexdual: Python module not built with HEXDUAL_SANITIZE")
  return()
endif()

if(EXISTS /usr/bin/python3)
  set(_hexdual_default_python /usr/bin/python3)
else()
  set(_hexdual_default_python "")
endif()
set(HEXDUAL_PYTHON "${_hexdual_default_python}" CACHE FILEPATH "Python interpreter the module is built for")
if(HEXDUAL_PYTHON)
  set(Python_EXECUTABLE "${HEXDUAL_PYTHON}")
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  message(STATUS "hexdual: no Python 3 development files: the Python module is not built")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "hexdual: pybind11 not found (Debian: pybind11-dev): the Python module is not built")
  return()
endif()

# One registration function per layer: py_<layer>.cpp defines register_<layer>(module), and
# module.cpp calls those of the layers listed here (the list of calls is generated below),
# so a new layer joins the module by its name here and its py_<layer>.cpp.
set(_srcs ${CMAKE_CURRENT_SOURCE_DIR}/module.cpp ${CMAKE_CURRENT_SOURCE_DIR}/convert.cpp ${CMAKE_CURRENT_SOURCE_DIR}/array_convert.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/dict_writer.cpp)
set(_layers "")
foreach(layer core dual templates refine)
  list(APPEND _srcs ${CMAKE_CURRENT_SOURCE_DIR}/py_${layer}.cpp)
  string(APPEND _layers "HEXDUAL_PY_LAYER(${layer})\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/hexdual_py_layers.inc.tmp "${_layers}")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/hexdual_py_layers.inc.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/hexdual_py_layers.inc COPYONLY)

pybind11_add_module(hexdual_python MODULE NO_EXTRAS ${_srcs})
set_target_properties(hexdual_python PROPERTIES OUTPUT_NAME hexdual
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(hexdual_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hexdual_python PRIVATE hexdual_cli_common hexdual_warnings)

# Install destination: the interpreter's site-packages, as a path under the install prefix
# when it lies under /usr/local or sys.prefix (Debian: lib/python3.11/dist-packages under
# /usr/local), so that `cmake --install build` puts it where `python3` finds it and
# `--prefix P` moves it under P.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import os, sys, sysconfig\np = sysconfig.get_path('platlib')\nfor root in ('/usr/local', sys.prefix):\n    if p.startswith(root + '/'):\n        print(os.path.relpath(p, root)); break\nelse:\n    print(p)"
  OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(HEXDUAL_PYTHON_INSTALL_DIR "${_site}" CACHE STRING "Where cmake --install puts the Python module (relative: under the prefix)")
install(TARGETS hexdual_python LIBRARY DESTINATION ${HEXDUAL_PYTHON_INSTALL_DIR})
message(STATUS "hexdual: Python module for ${Python_EXECUTABLE} (${Python_VERSION}), installed to ${HEXDUAL_PYTHON_INSTALL_DIR}")

# tests/CMakeLists.txt registers the pytest suite (after enable_testing) with this interpreter.
set_property(GLOBAL PROPERTY HEXDUAL_PYTHON_EXECUTABLE "${Python_EXECUTABLE}")
