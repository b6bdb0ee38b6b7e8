# The records of `cfid identify`, shared with the Python module (python/), which returns them
# parsed: one writer of their fields.
add_library(cfid_records STATIC records.cpp)
target_link_libraries(cfid_records PUBLIC cfid::cfid nlohmann_json::nlohmann_json)
target_include_directories(cfid_records PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(cfid_records PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the Python module

# The subcommands as a library, so that the cfid executable (main.cpp) and the command-line fuzz
# target (fuzz/) run the same code.
add_library(cfid_cli STATIC
  run.cpp
  bench_command.cpp
  compile_command.cpp
  error_line.cpp
  evaluation_plots.cpp
  evaluate_command.cpp
  hypothesize_command.cpp
  identify_command.cpp
  identify_options.cpp
  track_options.cpp
  inspect_command.cpp
  simulate_command.cpp
)
target_link_libraries(cfid_cli PUBLIC cfid::cfid cfid_records cfid_bench_support CLI11::CLI11 nlohmann_json::nlohmann_json)
# MPI only here, never in the cfid library: `cfid compile` under mpirun or srun shares the
# formations among the ranks (mpi_compile.cpp); without MPI it says so (mpi_unavailable.cpp).
if(MPI_CXX_FOUND)
  target_sources(cfid_cli PRIVATE mpi_compile.cpp)
  target_link_libraries(cfid_cli PUBLIC MPI::MPI_CXX)
else()
  target_sources(cfid_cli PRIVATE mpi_unavailable.cpp)
endif()
# The plot is written atomically by the library's one file writer.
target_include_directories(cfid_cli PRIVATE ${PROJECT_SOURCE_DIR}/lib)

add_executable(cfid_app main.cpp)
set_target_properties(cfid_app PROPERTIES OUTPUT_NAME cfid RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(cfid_app PRIVATE cfid_cli)
