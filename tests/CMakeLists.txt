# Every folder under tests/ with its own CMakeLists.txt is a test family
# (c/: Check suites of libracs; firmware/: host-built firmware logic and simavr; ...).
file(GLOB _dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
