# Benchmarks (SPEC §5). Built with the project, never run by ctest: speed is measured here, not
# asserted in unit tests.
find_package(benchmark REQUIRED)

add_executable(cfid_compile_bench compile_bench.cpp)
target_link_libraries(cfid_compile_bench PRIVATE cfid::cfid cfid_bench_support benchmark::benchmark)
target_include_directories(cfid_compile_bench PRIVATE ${PROJECT_SOURCE_DIR}/lib)

add_executable(cfid_identify_bench identify_bench.cpp)
target_link_libraries(cfid_identify_bench PRIVATE cfid::cfid cfid_bench_support benchmark::benchmark)
target_compile_definitions(cfid_identify_bench PRIVATE CFID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Agreement campaigns (scripts/agreement.sh): cfid's routes against independent ones on many
# random cases. Not a test: it runs for most of an hour.
add_executable(cfid_agreement agreement.cpp)
target_link_libraries(cfid_agreement PRIVATE cfid::cfid)
target_include_directories(cfid_agreement PRIVATE ${PROJECT_SOURCE_DIR}/lib ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(cfid_agreement PRIVATE CFID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
