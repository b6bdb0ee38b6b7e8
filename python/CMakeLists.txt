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
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "the Python module needs pybind11 (Debian: pybind11-dev, which scripts/install-deps.sh "
                      "installs); -DCFID_BUILD_PYTHON=OFF builds without the module")
endif()

# NO_EXTRAS: no link-time optimisation (its serial LTRANS jobs warn) and no stripping.
pybind11_add_module(cfid_python MODULE NO_EXTRAS cfid_module.cpp)
set_target_properties(cfid_python PROPERTIES OUTPUT_NAME cfid LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(cfid_python PRIVATE cfid::cfid cfid_records)

# Under the prefix, where the interpreter looks: Debian's reads PREFIX/lib/python3.X/dist-packages
# for /usr/local and /usr/lib/python3/dist-packages for /usr; others PREFIX/lib/python3.X/site-packages.
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sys; debian = any(p.endswith('dist-packages') for p in sys.path); v = f'python{sys.version_info[0]}.{sys.version_info[1]}'; print('lib/python3/dist-packages' if debian and '${CMAKE_INSTALL_PREFIX}' == '/usr' else f'lib/{v}/' + ('dist-packages' if debian else 'site-packages'))"
  OUTPUT_VARIABLE CFID_PYTHON_DEFAULT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(CFID_PYTHON_INSTALL_DIR "" CACHE STRING "Where cmake --install puts the module, under the prefix (empty: where the interpreter looks)")
set(module_dir ${CFID_PYTHON_DEFAULT_DIR})
if(CFID_PYTHON_INSTALL_DIR)
  set(module_dir ${CFID_PYTHON_INSTALL_DIR})
endif()
set(CFID_PYTHON_MODULE_DIR ${module_dir} PARENT_SCOPE)  # for tests/ (the package test)
install(TARGETS cfid_python LIBRARY DESTINATION ${module_dir})

if(CFID_BUILD_TESTS)
  # The pytest suite (python/tests/), against the command line's answers on the bundled examples.
  add_test(NAME PythonModule
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # Alone: one test measures that a batch lets another Python thread run, by its rate.
  set_tests_properties(PythonModule PROPERTIES RUN_SERIAL ON
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CFID_BINARY=$<TARGET_FILE:cfid_app>;CFID_SOURCE_DIR=${PROJECT_SOURCE_DIR};CFID_TEST_TMPDIR=${PROJECT_BINARY_DIR}/tests/tmp/python")
endif()
