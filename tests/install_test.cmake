# The installed package from another project's side (ctest's InstallAndUseThePackage): installs
# the build into a fresh prefix, then builds examples/cpp against it with find_package(cfid) and,
# separately, with pkg-config's flags and the umbrella header, runs both programs, the installed
# cfid command and (when built) the installed Python module on the bundled example, and checks
# their answers.
# Usage: cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DCXX=... -DLIBDIR=lib [-DPYTHON=python3
#        -DPYTHON_DIR=lib/python3.X/dist-packages] -P install_test.cmake
foreach(var BUILD_DIR SOURCE_DIR WORK_DIR CXX LIBDIR)
  if("${${var}}" STREQUAL "")
    message(FATAL_ERROR "install_test.cmake: ${var} is not set")
  endif()
endforeach()

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

# The vertex-face reading's answer, as examples/paper/README.md states it.
set(expected "^several vertex-face-x\\+y-\n  also consistent: edge-face-y- edge-face-x\\+ face-face\n")

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# CMake: the example project, configured against the prefix only.
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/cpp -B ${WORK_DIR}/example -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK_DIR}/example)
run(${WORK_DIR}/example/identify_paper ${SOURCE_DIR}/examples/paper)
if(NOT run_output MATCHES "${expected}")
  message(FATAL_ERROR "identify_paper built with find_package(cfid) answered:\n${run_output}")
endif()

# pkg-config: the same program from the compiler's command line, through <cfid/cfid.hpp>.
find_program(PKG_CONFIG pkg-config REQUIRED)
set(ENV{PKG_CONFIG_PATH} ${prefix}/${LIBDIR}/pkgconfig)
run(${PKG_CONFIG} --cflags --libs cfid)
string(STRIP "${run_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
file(READ ${SOURCE_DIR}/examples/cpp/identify_paper.cpp source)
string(REGEX REPLACE "#include <cfid/[a-z_]+\\.hpp>\n" "" source "${source}")
file(WRITE ${WORK_DIR}/umbrella.cpp "#include <cfid/cfid.hpp>\n${source}")
run(${CXX} -std=c++17 -O1 ${WORK_DIR}/umbrella.cpp -o ${WORK_DIR}/umbrella ${flags})
run(${WORK_DIR}/umbrella ${SOURCE_DIR}/examples/paper)
if(NOT run_output MATCHES "${expected}")
  message(FATAL_ERROR "identify_paper built with pkg-config answered:\n${run_output}")
endif()

# The installed command.
run(${prefix}/bin/cfid compile ${SOURCE_DIR}/examples/paper/hypotheses.json -o ${WORK_DIR}/paper.cfidlib)
run(${prefix}/bin/cfid inspect ${WORK_DIR}/paper.cfidlib --json)
if(NOT run_output MATCHES "\"name\": *\"face-face\"")
  message(FATAL_ERROR "the installed cfid inspect printed:\n${run_output}")
endif()

# The installed Python module, from the prefix alone.
if(PYTHON)
  set(ENV{PYTHONPATH} ${prefix}/${PYTHON_DIR})
  # Lines, not semicolons: run() passes its arguments on as a CMake list.
  run(${PYTHON} -c "import cfid, numpy
library = cfid.Library.load('${WORK_DIR}/paper.cfidlib')
identifier = cfid.Identifier(library, cfid.load_sensor('${SOURCE_DIR}/examples/paper/sensor-vertex-face.json'))
record = identifier.identify(numpy.array([0.2225, 0.5607, -17.1993, 73.5517, 20.3376, 3.1301]))[0]
print(cfid.__file__, record['case'], record['best'])")
  if(NOT run_output MATCHES "^${prefix}/${PYTHON_DIR}/cfid[^ ]*\\.so several vertex-face-x\\+y-")
    message(FATAL_ERROR "the installed Python module answered:\n${run_output}")
  endif()
endif()
