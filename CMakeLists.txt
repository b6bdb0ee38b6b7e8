cmake_minimum_required(VERSION 3.20)
project(cfid VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CFID_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CFID_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The libFuzzer targets (fuzz/, docs/fuzzing.md); clang only. Everything in such a build is
# compiled with coverage feedback for libFuzzer and AddressSanitizer and UndefinedBehaviorSanitizer
# (any report aborts), so it is a build of its own: scripts/build-asan.sh's build-asan, where the
# fuzz targets and the whole suite under the sanitizers share one compile of the library.
option(CFID_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
# The Python module (python/, pybind11). Not in the sanitizer and fuzzer builds: a module built
# with the sanitizers loads into python3 only with their runtimes preloaded.
option(CFID_BUILD_PYTHON "Build the Python module cfid (pybind11)" ON)
# The batched face-form kernel is written for the compiler to vectorise; -march=native lets it
# use the machine's widest vectors (AVX2, AVX-512). It is a PUBLIC option of the cfid target
# (lib/CMakeLists.txt): Eigen's fixed-size types change alignment with the instruction set, so
# every program that links cfid must be compiled with it too, which linking cfid::cfid does.
# Turn off for a library that must run on older CPUs than the one that built it.
option(CFID_NATIVE "Optimise for the building machine's CPU (-march=native)" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
# The install folders (CMAKE_INSTALL_LIBDIR, ...), before the folders that use them (tests/,
# python/, the install rules at the end).
include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(Cddgmp REQUIRED)   # cmake/FindCddgmp.cmake: libcddgmp and GMP, never libcdd
find_package(Qhull CONFIG REQUIRED)  # Qhull::qhull_r, the reentrant C library
# MPI::MPI_CXX for `cfid compile` under mpirun or srun (app/ only); optional, since a compile
# on one machine does not need it (scripts/install-deps.sh installs OpenMPI).
find_package(MPI COMPONENTS CXX)

# Sanitizers for the whole build (scripts/sanitize.sh, docs/testing.md): a comma-separated list
# for -fsanitize=, such as "address,undefined" or "thread". Every target gets it, the cfid binary
# the command-line tests run included, so that a report in a child process fails its test too.
# -fno-sanitize-recover=all makes every report fatal; the frame pointers give the stacks.
set(CFID_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")
if(CFID_SANITIZE)
  add_compile_options(-fsanitize=${CFID_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CFID_SANITIZE})
endif()
set(CFID_PYTHON_MODULE OFF)
if(CFID_BUILD_PYTHON AND NOT CFID_SANITIZE AND NOT CFID_BUILD_FUZZERS)
  set(CFID_PYTHON_MODULE ON)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(CFID_NATIVE)
  # GCC 12 reports a false "may be used uninitialized" inside its own AVX-512 intrinsics when
  # they are inlined into Eigen's matrix-vector product (GCC bug 105593); -Wuninitialized stays.
  # Built with sanitizers at -O1, GCC reports the same false positive as definite
  # (-Wuninitialized; lib/offline/double_description.cpp, membership.cpp, solid_angle.cpp,
  # tests/online/identify_test.cpp), so those builds go without it and rely on the normal build's.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
    if(CFID_SANITIZE)
      add_compile_options(-Wno-uninitialized)
    endif()
  endif()
endif()

if(CFID_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CFID_BUILD_FUZZERS needs clang (configure with CXX=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(lib)
add_subdirectory(bench/support)  # `cfid bench` and bench/ share it
add_subdirectory(app)
add_subdirectory(examples)

if(CFID_BUILD_TESTS)
  enable_testing()
endif()
# Before tests/: the package test installs the module too and imports it from the prefix.
if(CFID_PYTHON_MODULE)
  add_subdirectory(python)
endif()
if(CFID_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CFID_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CFID_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# `cmake --install build [--prefix P]`: the headers, libcfid, the cfid command, a CMake package
# (find_package(cfid CONFIG) then cfid::cfid) and a pkg-config file, all relocatable.
include(CMakePackageConfigHelpers)
set(CFID_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cfid)
install(DIRECTORY include/cfid DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cfid EXPORT cfidTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cfid_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT cfidTargets NAMESPACE cfid:: DESTINATION ${CFID_CMAKE_DIR})
configure_package_config_file(cmake/cfidConfig.cmake.in ${PROJECT_BINARY_DIR}/cfidConfig.cmake
                              INSTALL_DESTINATION ${CFID_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cfidConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cfidConfig.cmake ${PROJECT_BINARY_DIR}/cfidConfigVersion.cmake
              cmake/FindCddgmp.cmake
        DESTINATION ${CFID_CMAKE_DIR})
set(CFID_PC_CFLAGS "")
if(CFID_NATIVE)
  set(CFID_PC_CFLAGS " -march=native")  # as cfid::cfid's users get it (see CFID_NATIVE)
endif()
# The prefix relative to the pkg-config folder (LIBDIR/pkgconfig: `../..` for lib, `../../..`
# for Debian's lib/x86_64-linux-gnu under /usr).
file(RELATIVE_PATH CFID_PC_PREFIX_FROM_PCFILEDIR /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" CFID_PC_PREFIX_FROM_PCFILEDIR "${CFID_PC_PREFIX_FROM_PCFILEDIR}")
configure_file(cmake/cfid.pc.in ${PROJECT_BINARY_DIR}/cfid.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cfid.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
