# system: end to end: a small crucible charged through the whole simulated cell
# (racs-simcell: racsd's cell, rendered rig, firmware under simavr) by the
# robot client. Only in the normal build: fw_pty (simavr) is not built with
# the sanitizers (tests/host does the same). The folder sorts after firmware/ and host/, whose
# targets and properties it uses.
if(NOT RACS_BUILD_HOST OR RACS_SANITIZE)
  return()
endif()
get_property(_fw_elf GLOBAL PROPERTY RACS_FW_ELF)
if(NOT _fw_elf OR NOT TARGET fw_pty)
  return()
endif()
set(_py ${PROJECT_SOURCE_DIR}/.venv/bin/python)
add_test(NAME system.charge
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_charge.py)
set_tests_properties(system.charge PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf};RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 240 RUN_SERIAL TRUE)
