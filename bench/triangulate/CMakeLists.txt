# bench-triangulate: ray-plane throughput and the step-block accuracy. It has
# its own CMakeLists because it shares the step-block simulator with the
# Check suite (tests/c/support/stepblock_sim.c).
add_executable(bench-triangulate bench_triangulate.c
  ${PROJECT_SOURCE_DIR}/tests/c/support/stepblock_sim.c)
target_include_directories(bench-triangulate PRIVATE ${PROJECT_SOURCE_DIR}/tests/c/support
  ${PROJECT_SOURCE_DIR}/lib/libracs/src)
target_link_libraries(bench-triangulate PRIVATE racs_bench)
target_compile_options(bench-triangulate PRIVATE ${RACS_WARNINGS})
set_target_properties(bench-triangulate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
