# RACS: one CMake build for libracs, the host programs, the C tests and the benchmarks.
# The firmware is built by firmware/Makefile with avr-gcc (a cross build CMake would only complicate).
cmake_minimum_required(VERSION 3.18)
# The version lives in one place, include/racs/common.h; CMake reads it from there.
include(${CMAKE_CURRENT_SOURCE_DIR}/lib/libracs/version.cmake)
project(racs VERSION ${RACS_VERSION} LANGUAGES C CXX)

option(RACS_BUILD_TESTS "Build the Check test suites" ON)
option(RACS_BUILD_HOST "Build racsd and racs-calib (needs OpenCV and Eigen)" ON)
option(RACS_BUILD_BENCH "Build the benchmark programs under bench/" ON)
option(RACS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Warnings are errors everywhere in our own code (docs/conventions.md).
set(RACS_WARNINGS -Wall -Wextra -Wpedantic -Werror)

if(RACS_SANITIZE)
  # -O1 as the sanitizers' own docs advise: at -O0 the Eigen and OpenCV-heavy
  # host stages run several times slower and time out on a loaded 2-core machine.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
enable_testing()

add_subdirectory(lib/libracs)

# The firmware image and the host programs come before the tests, which use their targets.
add_subdirectory(firmware)
if(RACS_BUILD_HOST AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/host/CMakeLists.txt)
  add_subdirectory(host)
endif()
if(RACS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RACS_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Precompiled Eigen/OpenCV/standard headers for the C++ host targets (cmake/host_pch.cmake).
option(RACS_HOST_PCH "Precompile the host code's common headers" ON)
if(RACS_HOST_PCH)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/host_pch.cmake)
  racs_host_precompiled_headers()
endif()
