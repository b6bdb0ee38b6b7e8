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

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_package(Cddgmp REQUIRED)   # cmake/FindCddgmp.cmake: libcddgmp and GMP, never libcdd

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(lib)
add_subdirectory(app)

if(CFID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CFID_BUILD_BENCH)
  add_subdirectory(bench)
endif()
