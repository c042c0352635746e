# Install into a scratch prefix and build the integrator example against the
# *installed* library, once with find_package(racs) and once with pkg-config.
if(NOT RACS_SANITIZE)
  add_test(NAME install.example
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(install.example PROPERTIES TIMEOUT 300)
endif()
