# Check suites for libracs: every tests/c/test_NAME.c becomes the executable
# test_NAME and the CTest test "c.NAME". Shared helpers live in tests/c/support/.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)

file(GLOB _support CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.c)
add_library(racs_test_support STATIC ${_support} ${CMAKE_CURRENT_SOURCE_DIR}/support/empty.c)
target_include_directories(racs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(racs_test_support PUBLIC racs_static PkgConfig::CHECK m)
target_compile_options(racs_test_support PRIVATE ${RACS_WARNINGS})

file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${_tests})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" short ${name})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE racs_test_support)
  # Tests may reach the library's private headers (src/) to test internals.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/lib/libracs/src)
  target_compile_options(${name} PRIVATE ${RACS_WARNINGS})
  add_test(NAME c.${short} COMMAND ${name})
  # Tests find ../shared/data relative to the project root.
  set_tests_properties(c.${short} PROPERTIES
    ENVIRONMENT "RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR};CK_DEFAULT_TIMEOUT=120"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endforeach()
