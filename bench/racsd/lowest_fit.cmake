# The lowest-fit planner, bench-racsd's baseline, which host.planner also
# tests: compiled once into a library that both link (included from
# tests/host and bench/racsd; whichever comes first defines it).
include_guard(GLOBAL)
add_library(racs_lowest_fit STATIC ${CMAKE_CURRENT_LIST_DIR}/lowest_fit.cpp)
target_include_directories(racs_lowest_fit PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(racs_lowest_fit PUBLIC racs_host)
target_compile_options(racs_lowest_fit PRIVATE -Wall -Wextra -Wpedantic -Werror)
