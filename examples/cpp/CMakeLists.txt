# The C++ examples: built with cfid's own build (examples/CMakeLists.txt adds this folder), or on
# their own against an installed cfid, as another project would use it:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-example
cmake_minimum_required(VERSION 3.20)
project(cfid_examples LANGUAGES CXX)
if(NOT TARGET cfid::cfid)
  find_package(cfid CONFIG REQUIRED)
endif()
add_executable(identify_paper identify_paper.cpp)
target_link_libraries(identify_paper PRIVATE cfid::cfid)
