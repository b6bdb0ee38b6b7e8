find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest executable per library source, in the folder of its layer, as tests/ mirrors
# lib/; the command line's tests are in app/, their shared helpers in support/.
function(cfid_add_test source)
  get_filename_component(name ${source} NAME)
  add_executable(${name} ${source}.cpp)
  target_link_libraries(${name} PRIVATE cfid::cfid GTest::gtest GTest::gtest_main)
  # lib/ too: tests mirror lib/ and may check its private pieces against each other.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/lib)
  target_compile_definitions(${name} PRIVATE
    CFID_BINARY="$<TARGET_FILE:cfid_app>"
    CFID_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CFID_TEST_TMPDIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# The layers of include/cfid/ and lib/: every include points to its own layer or an earlier one.
add_test(NAME LayersPointDown COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                                      -P ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.cmake)

cfid_add_test(model/wrench_test)
cfid_add_test(model/contact_test)
cfid_add_test(model/cone_test)
cfid_add_test(offline/double_description_test)
cfid_add_test(offline/cone_hull_test)
cfid_add_test(offline/exact_predicates_test)
cfid_add_test(offline/integer_double_description_test)
cfid_add_test(online/lp_test)
cfid_add_test(offline/cdd_format_test)
target_link_libraries(cdd_format_test PRIVATE Cddgmp::Cddgmp)  # cddlib's reader checks the files
cfid_add_test(online/nnls_test)
cfid_add_test(online/distance_test)
cfid_add_test(model/polyhedron_test)
cfid_add_test(io/mesh_file_test)
cfid_add_test(online/membership_test)
cfid_add_test(offline/nesting_test)
cfid_add_test(offline/neighbours_test)
cfid_add_test(online/tracker_test)
cfid_add_test(online/solid_angle_test)
cfid_add_test(online/identify_test)
cfid_add_test(io/hypotheses_test)
cfid_add_test(offline/hypothesize_test)
cfid_add_test(app/hypothesize_cli_test)
target_link_libraries(hypothesize_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(hypothesize_cli_test cfid_app)
cfid_add_test(io/sensor_test)
cfid_add_test(offline/library_test)
cfid_add_test(app/cli_test)
add_dependencies(cli_test cfid_app)
cfid_add_test(online/monte_carlo_test)
cfid_add_test(io/readings_test)
cfid_add_test(evaluation/simulate_test)
cfid_add_test(evaluation/evaluate_test)
cfid_add_test(online/evidence_test)
cfid_add_test(app/identify_cli_test)
target_link_libraries(identify_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(identify_cli_test cfid_app)

# The C++ example runs on the bundled example and gives the answer examples/paper/README.md states.
add_test(NAME ExampleIdentifyPaper
         COMMAND identify_paper ${PROJECT_SOURCE_DIR}/examples/paper)
set_tests_properties(ExampleIdentifyPaper PROPERTIES PASS_REGULAR_EXPRESSION "^several vertex-face-x\\+y-\n  also consistent: edge-face-y- edge-face-x\\+ face-face\n")
# The installed package, used by another project (tests/install_test.cmake). Not in the
# sanitizer builds: their libcfid.a needs the sanitizer runtimes, which cfid::cfid does not carry.
if(NOT CFID_SANITIZE AND NOT CFID_BUILD_FUZZERS)
  add_test(NAME InstallAndUseThePackage
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/tmp/install -DCXX=${CMAKE_CXX_COMPILER}
                   -DPYTHON=${CFID_PYTHON_EXECUTABLE}
                   -DPYTHON_DIR=${CFID_PYTHON_MODULE_DIR} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
endif()
cfid_add_test(app/evaluate_cli_test)
target_link_libraries(evaluate_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(evaluate_cli_test cfid_app)
cfid_add_test(app/bench_cli_test)
target_link_libraries(bench_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(bench_cli_test cfid_app)
cfid_add_test(app/scene_cli_test)
target_link_libraries(scene_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(scene_cli_test cfid_app)
cfid_add_test(app/compile_cli_test)
target_link_libraries(compile_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(compile_cli_test cfid_app)
# cfid compile under mpirun, only where CMake found MPI and its launcher (CI installs OpenMPI
# through scripts/install-deps.sh).
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  cfid_add_test(app/mpi_cli_test)
  target_link_libraries(mpi_cli_test PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(mpi_cli_test PRIVATE CFID_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(mpi_cli_test cfid_app)
endif()
cfid_add_test(app/track_cli_test)
target_link_libraries(track_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(track_cli_test cfid_app)
cfid_add_test(app/limits_cli_test)
target_link_libraries(limits_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(limits_cli_test cfid_app)
