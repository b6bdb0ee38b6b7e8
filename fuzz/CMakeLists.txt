# One libFuzzer target per input cfid reads (docs/fuzzing.md); scripts/fuzz.sh builds and runs
# them. The top-level CMakeLists.txt compiles everything with -fsanitize=fuzzer-no-link,address,
# undefined; the targets link libFuzzer's main as well.
function(cfid_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE cfid::cfid ${ARGN})
  # The from-bytes parsers are private to lib/ (lib/io/parsers.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE CFID_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

cfid_add_fuzzer(hypotheses_fuzzer)
cfid_add_fuzzer(sensor_fuzzer)
cfid_add_fuzzer(scene_fuzzer)
cfid_add_fuzzer(mesh_fuzzer)
cfid_add_fuzzer(readings_fuzzer)
cfid_add_fuzzer(readings_stream_fuzzer)
cfid_add_fuzzer(library_fuzzer ZLIB::ZLIB)
cfid_add_fuzzer(cli_fuzzer cfid_cli)
target_include_directories(cli_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/app)
