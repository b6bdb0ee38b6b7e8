add_library(cfid
  cdd_adapter.cpp
  cdd_format.cpp
  cone.cpp
  csv.cpp
  contact.cpp
  distance.cpp
  double_description.cpp
  exact_predicates.cpp
  error.cpp
  error_box.cpp
  evaluate.cpp
  evidence.cpp
  file_io.cpp
  hypotheses.cpp
  hypothesize.cpp
  identify.cpp
  json_reader.cpp
  library.cpp
  parallel_compile.cpp
  lp.cpp
  membership.cpp
  neighbours.cpp
  nesting.cpp
  solid_angle.cpp
  mesh_file.cpp
  monte_carlo.cpp
  nnls.cpp
  polyhedron.cpp
  readings.cpp
  simulate.cpp
  tracker.cpp
  scene.cpp
  sensor.cpp
  sensor_error.cpp
  wrench.cpp
)
add_library(cfid::cfid ALIAS cfid)
target_compile_features(cfid PUBLIC cxx_std_17)
target_include_directories(cfid PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(cfid
  PUBLIC Eigen3::Eigen
  PRIVATE Cddgmp::Cddgmp Qhull::qhull_r nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
if(CFID_NATIVE)
  target_compile_options(cfid PUBLIC -march=native)
endif()
# The Python module (a shared object) links this static library: position-independent code then,
# without semantic interposition, so that calls inside the library are still bound (and inlined)
# as in an executable.
if(CFID_PYTHON_MODULE)
  set_target_properties(cfid PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(cfid PRIVATE -fno-semantic-interposition)
endif()
