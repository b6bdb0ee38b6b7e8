# What bench/ and `cfid bench` share: the benchmark cones, GLPK's membership LP, the FMA
# throughput measurement and the machine comparison. GLPK is needed here only.
find_library(GLPK_LIBRARY glpk REQUIRED)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)

add_library(cfid_bench_support STATIC
  bench_cones.cpp
  fma_peak.cpp
  glpk_membership.cpp
  machine_bench.cpp
)
target_include_directories(cfid_bench_support
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  PRIVATE ${PROJECT_SOURCE_DIR}/lib ${GLPK_INCLUDE_DIR})
target_link_libraries(cfid_bench_support PUBLIC cfid::cfid PRIVATE ${GLPK_LIBRARY})
