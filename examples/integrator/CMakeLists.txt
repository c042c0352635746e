# A robot-controller integrator's build: copy this folder, point
# CMAKE_PREFIX_PATH at the RACS install prefix, and build.
cmake_minimum_required(VERSION 3.18)
project(racs_integrator_example C)
find_package(racs 0.1 REQUIRED)
add_executable(racs_integrator_example main.c)
target_link_libraries(racs_integrator_example PRIVATE racs::racs)
