# The Python module `cfid` (cfid_module.cpp), built into build/python/ so that
# `PYTHONPATH=build/python python3 -c "import cfid"` works from the build tree, and installed
# where that interpreter looks under the prefix (Debian, prefix /usr/local:
# /usr/local/lib/python3.11/dist-packages).
# Debian's interpreter, which has the packages scripts/install-deps.sh installs (NumPy, pytest,
# matplotlib), rather than whichever python3 comes first on PATH; -DPython3_EXECUTABLE=... builds
# for another (it needs NumPy, and pytest for the tests).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(CFID_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)  # for tests/ (the package test)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation (its serial LTRANS jobs warn) and no stripping.
pybind11_add_module(cfid_python MODULE NO_EXTRAS cfid_module.cpp)
set_target_properties(cfid_python PROPERTIES OUTPUT_NAME cfid LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(cfid_python PRIVATE cfid::cfid cfid_records)

# lib/python3.X/dist-packages (Debian's interpreters) or site-packages (others).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sys; kind = 'dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{kind}')"
  OUTPUT_VARIABLE CFID_PYTHON_DEFAULT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(CFID_PYTHON_INSTALL_DIR ${CFID_PYTHON_DEFAULT_DIR} CACHE STRING "Where cmake --install puts the module, under the prefix")
install(TARGETS cfid_python LIBRARY DESTINATION ${CFID_PYTHON_INSTALL_DIR})

if(CFID_BUILD_TESTS)
  # The pytest suite (python/tests/), against the command line's answers on the bundled examples.
  add_test(NAME PythonModule
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # Alone: one test measures that a batch lets another Python thread run, by its rate.
  set_tests_properties(PythonModule PROPERTIES RUN_SERIAL ON
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CFID_BINARY=$<TARGET_FILE:cfid_app>;CFID_SOURCE_DIR=${PROJECT_SOURCE_DIR};CFID_TEST_TMPDIR=${PROJECT_BINARY_DIR}/tests/tmp/python")
endif()
