# system: end to end. system.render (the renderer, the physics and racsd's
# vision stages against ground truth) runs in both builds; system.charge (a
# small crucible charged through the whole simulated cell: racs-simcell with
# racsd's cell, rendered rig, firmware under simavr, driven by the robot
# client) only in the normal build: fw_pty (simavr) is not built with the
# sanitizers (tests/host does the same). The folder sorts after firmware/ and
# host/, whose targets and properties it uses.
if(NOT RACS_BUILD_HOST)
  return()
endif()

add_executable(system_test_render ${CMAKE_CURRENT_SOURCE_DIR}/test_render.cpp)
target_include_directories(system_test_render PRIVATE ${PROJECT_SOURCE_DIR}/tests/host)
target_link_libraries(system_test_render PRIVATE racs_sim)
target_compile_options(system_test_render PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME system.render COMMAND system_test_render)
set_tests_properties(system.render PROPERTIES TIMEOUT 120
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/host/lsan.supp:print_suppressions=0")

# system.sphere_pour: the engine's validation pour (docs/demo.md, "Validation");
# in both builds (Debian's libbullet is not instrumented; the checks of our
# side of it are).
add_executable(system_test_sphere_pour ${CMAKE_CURRENT_SOURCE_DIR}/test_sphere_pour.cpp)
target_include_directories(system_test_sphere_pour PRIVATE ${PROJECT_SOURCE_DIR}/tests/host)
target_link_libraries(system_test_sphere_pour PRIVATE racs_sim)
target_compile_options(system_test_sphere_pour PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME system.sphere_pour COMMAND system_test_sphere_pour)
set_tests_properties(system.sphere_pour PROPERTIES TIMEOUT 900
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/host/lsan.supp:print_suppressions=0")

if(RACS_SANITIZE)
  return()
endif()
# system.rigid_world: the Bullet charge on a few bodies (docs/demo.md); normal
# build only. 0.4 s of CPU; the timeout leaves room for a loaded machine.
add_executable(system_test_rigid_world ${CMAKE_CURRENT_SOURCE_DIR}/test_rigid_world.cpp)
target_include_directories(system_test_rigid_world PRIVATE ${PROJECT_SOURCE_DIR}/tests/host)
target_link_libraries(system_test_rigid_world PRIVATE racs_sim)
target_compile_options(system_test_rigid_world PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME system.rigid_world COMMAND system_test_rigid_world)
set_tests_properties(system.rigid_world PROPERTIES TIMEOUT 900
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/host/lsan.supp:print_suppressions=0")

get_property(_fw_elf GLOBAL PROPERTY RACS_FW_ELF)
if(NOT _fw_elf OR NOT TARGET fw_pty)
  return()
endif()
set(_py ${PROJECT_SOURCE_DIR}/.venv/bin/python)
# The end-to-end tests below wait by count and condition, not by time; their
# TIMEOUT is a hang guard, wide enough for a machine whose two cores are also
# running two busy loops (simcell_faults took 298 s at load 6-13, 85 s idle).
add_test(NAME system.charge
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_charge.py)
set_tests_properties(system.charge PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf};RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR};RACS_LIBRARY=$<TARGET_FILE:racs>"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 900 RUN_SERIAL TRUE)

# fault injection end to end on the simulated cell (docs/reliability.md):
# serial corruption and lost frames (fw_pty's relay), controller resets, camera
# stalls, client disconnects, SIGKILL of racs-simcell, a full disk
add_test(NAME system.simcell_faults
  COMMAND ${_py} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_simcell_faults.py)
set_tests_properties(system.simcell_faults PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACSD=$<TARGET_FILE:racsd>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf};RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 900)

add_test(NAME system.simcell_kill
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_simcell_kill.py)
set_tests_properties(system.simcell_kill PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 60)

# the sim port's grammar and error replies (the robot protocol's reader and field parser)
add_test(NAME system.simcell_port
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_simcell_port.py)
set_tests_properties(system.simcell_port PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf};RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)

# a run stopped by an error still writes its report (completed: false)
add_test(NAME system.failed_run_report
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_failed_run_report.py)
set_tests_properties(system.failed_run_report PROPERTIES
  ENVIRONMENT "RACS_SIMCELL=$<TARGET_FILE:racs-simcell>;RACS_FW_PTY=$<TARGET_FILE:fw_pty>;RACS_FW_ELF=${_fw_elf};RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR};RACS_LIBRARY=$<TARGET_FILE:racs>"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 900 RUN_SERIAL TRUE)
