# One folder per layer, each using only the layers before it in this list (docs/design.md,
# "Layout"): common, the model, the file formats, the offline geometry and compile, the online
# identification, the evaluation.
add_library(cfid
  common/error.cpp
  common/file_io.cpp
  model/cone.cpp
  model/contact.cpp
  model/error_box.cpp
  model/polyhedron.cpp
  model/wrench.cpp
  io/csv.cpp
  io/hypotheses.cpp
  io/json_reader.cpp
  io/mesh_file.cpp
  io/readings.cpp
  io/scene.cpp
  io/sensor.cpp
  offline/cdd_adapter.cpp
  offline/cdd_format.cpp
  offline/cone_hull.cpp
  offline/double_description.cpp
  offline/exact_predicates.cpp
  offline/hypothesize.cpp
  offline/integer_double_description.cpp
  offline/library.cpp
  offline/neighbours.cpp
  offline/nesting.cpp
  offline/parallel_compile.cpp
  online/distance.cpp
  online/evidence.cpp
  online/identify.cpp
  online/lp.cpp
  online/membership.cpp
  online/monte_carlo.cpp
  online/nnls.cpp
  online/sensor_error.cpp
  online/solid_angle.cpp
  online/tracker.cpp
  evaluation/evaluate.cpp
  evaluation/simulate.cpp
)
add_library(cfid::cfid ALIAS cfid)
target_compile_features(cfid PUBLIC cxx_std_17)
target_include_directories(cfid PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The private headers by their layer: #include "offline/cdd_adapter.hpp".
target_include_directories(cfid PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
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
