# bench-racsd: plan latency of racsd's cell (C++, links the host libraries).
if(NOT RACS_BUILD_HOST)
  return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/lowest_fit.cmake)
add_executable(bench-racsd ${CMAKE_CURRENT_SOURCE_DIR}/bench_racsd.cpp)
target_link_libraries(bench-racsd PRIVATE racs_lowest_fit racs_host racs_bench)
target_compile_options(bench-racsd PRIVATE -Wall -Wextra -Wpedantic -Werror)
set_target_properties(bench-racsd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
