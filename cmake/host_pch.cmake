# Precompiled headers for the C++ host code. Nearly every host translation unit
# reaches Eigen and OpenCV's core through base/rigid.h, and parsing them (with
# the standard library) was most of the CPU time of a small one: test_store.cpp
# 6.1 s -> 3.9 s of CPU, the whole release build 262 s -> 223 s (AMD EPYC, GCC 12;
# the tools' main.cpp files spend their 25-30 s in CLI11's code, not in parsing).
# racs_host compiles the header once per build tree; every other C++ target that
# links the host libraries and has the same compile options reuses it (GCC
# rejects a header built with other flags and then parses the text, so a
# mismatch costs time, never correctness). Headers stay included by every file
# that uses them: the precompiled set only makes them cheaper.
set(RACS_HOST_PCH_HEADERS
  <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring>
  <deque> <fstream> <functional> <map> <memory> <mutex> <random> <sstream> <stdexcept>
  <string> <thread> <vector>
  <Eigen/Geometry> <opencv2/core.hpp> <opencv2/imgproc.hpp>)
# A target uses the header when it links one of these directly.
set(RACS_HOST_PCH_LIBRARIES racs_host racs_sim racs_lowest_fit)

function(_racs_host_pch_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    _racs_host_pch_targets(${sub} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

function(racs_host_precompiled_headers)
  if(NOT TARGET racs_host)
    return()
  endif()
  target_precompile_headers(racs_host PRIVATE ${RACS_HOST_PCH_HEADERS})
  get_target_property(host_options racs_host COMPILE_OPTIONS)
  _racs_host_pch_targets(${PROJECT_SOURCE_DIR} targets)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(t STREQUAL "racs_host" OR NOT type MATCHES "^(EXECUTABLE|STATIC_LIBRARY)$")
      continue()
    endif()
    get_target_property(sources ${t} SOURCES)
    get_target_property(libs ${t} LINK_LIBRARIES)
    get_target_property(options ${t} COMPILE_OPTIONS)
    list(FILTER sources INCLUDE REGEX "\\.cpp$")
    set(links_host FALSE)
    foreach(l ${RACS_HOST_PCH_LIBRARIES})
      if(l IN_LIST libs)
        set(links_host TRUE)
      endif()
    endforeach()
    if(sources AND links_host AND "${options}" STREQUAL "${host_options}")
      target_precompile_headers(${t} REUSE_FROM racs_host)
    endif()
  endforeach()
endfunction()
