# Host tests: racsd and racs-calib. Each test_NAME.cpp is a plain C++ program
# (exit status non-zero with a message per failed check) registered as
# host.NAME; test_racsd.py drives the real racsd over TCP (pytest).
if(NOT RACS_BUILD_HOST)
  return()
endif()
file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# test_fw_pty runs the real firmware under simavr: not in the sanitizer build
# (libsimavr is not instrumented; tests/firmware does the same).
list(REMOVE_ITEM _tests ${CMAKE_CURRENT_SOURCE_DIR}/test_fw_pty.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_link_faults.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/test_camera_aravis.cpp)
foreach(src ${_tests})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" short ${name})
  add_executable(host_${name} ${src})
  target_link_libraries(host_${name} PRIVATE racs_host util)
  target_include_directories(host_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(host_${name} PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME host.${short} COMMAND host_${name})
  set_tests_properties(host.${short} PROPERTIES
    ENVIRONMENT "RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR};LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
endforeach()
# the lowest-fit planner lives with bench-racsd, its only user besides this test
include(${PROJECT_SOURCE_DIR}/bench/racsd/lowest_fit.cmake)
target_link_libraries(host_test_planner PRIVATE racs_lowest_fit)
# OpenCV's videoio backends (GStreamer plugins, libdc1394 through libusb) leak
# from modules they unload again, so LeakSanitizer cannot even name them; the
# camera test keeps ASan and UBSan but not leak detection. Our sources are
# leak-checked by every other host test.
if(RACS_SANITIZE)
  set_property(TEST host.camera APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
endif()

# A GigE Vision camera on loopback whose exposures are fw_pty's VSYNC edges
# (Aravis' simulated camera for GVCP, its own GVSP with the camera gate in chunk
# data): racsd's aravis: source end to end (test_racsd_hw_aravis.py).
add_executable(gev_vsync_camera ${CMAKE_CURRENT_SOURCE_DIR}/gev_vsync_camera.cpp)
target_link_libraries(gev_vsync_camera PRIVATE racs_host)
target_compile_options(gev_vsync_camera PRIVATE -Wall -Wextra -Wpedantic -Werror)

# GenICam cameras against Aravis' simulated GigE camera on 127.0.0.1, in a network
# namespace of its own: GigE Vision's control port (UDP 3956) is fixed, so a
# second run on the machine's loopback would collide. Needs root for `unshare -n`
# (as host.racsd_netns does); fails without it, never skips.
add_executable(host_test_camera_aravis ${CMAKE_CURRENT_SOURCE_DIR}/test_camera_aravis.cpp)
target_link_libraries(host_test_camera_aravis PRIVATE racs_host)
target_include_directories(host_test_camera_aravis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(host_test_camera_aravis PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_test(NAME host.camera_aravis
  COMMAND unshare -n sh -c "ip link set lo up && exec \"$0\"" $<TARGET_FILE:host_test_camera_aravis>)
# glib's type system and Aravis' GenICam cache keep their allocations until exit
# (10-20 s a run at load 9-13; beside two busy loops at load 20 one run took
# 59 s and one ran past the then 120 s budget)
set_tests_properties(host.camera_aravis PROPERTIES TIMEOUT 300
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1;RACS_GEV_VSYNC_CAMERA=$<TARGET_FILE:gev_vsync_camera>")

get_property(_fw_elf GLOBAL PROPERTY RACS_FW_ELF)
if(NOT RACS_SANITIZE AND _fw_elf)
  add_executable(host_test_fw_pty ${CMAKE_CURRENT_SOURCE_DIR}/test_fw_pty.cpp)
  target_link_libraries(host_test_fw_pty PRIVATE racs_host)
  target_include_directories(host_test_fw_pty PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(host_test_fw_pty PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME host.fw_pty COMMAND host_test_fw_pty)
  set_tests_properties(host.fw_pty PROPERTIES
    ENVIRONMENT "RACS_FW_ELF=${_fw_elf};RACS_FW_PTY=$<TARGET_FILE:fw_pty>" TIMEOUT 120)
  # serial bit errors and lost frames between the link and the firmware
  add_executable(host_test_link_faults ${CMAKE_CURRENT_SOURCE_DIR}/test_link_faults.cpp)
  target_link_libraries(host_test_link_faults PRIVATE racs_host util)
  target_include_directories(host_test_link_faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(host_test_link_faults PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME host.link_faults COMMAND host_test_link_faults)
  set_tests_properties(host.link_faults PROPERTIES
    ENVIRONMENT "RACS_FW_ELF=${_fw_elf};RACS_FW_PTY=$<TARGET_FILE:fw_pty>" TIMEOUT 120)
endif()

set(_py ${PROJECT_SOURCE_DIR}/.venv/bin/python)
add_test(NAME host.racsd_tcp
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd.py)
# the command lines of racsd, racs-calib and racs-simcell (docs/racsd.md, "Command lines")
add_test(NAME host.command_lines
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_command_lines.py)
set_tests_properties(host.command_lines PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_CALIB=$<TARGET_FILE:racs-calib>;RACS_SIMCELL=$<TARGET_FILE:racs-simcell>"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
# docs/robot-protocol.md's example exchanges replayed against racsd, byte for byte
add_test(NAME host.protocol_doc
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_protocol_doc.py)
set_tests_properties(host.protocol_doc PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
# disk full at every write of every job (an LD_PRELOAD shim; not under ASan, which must load first)
if(NOT RACS_SANITIZE)
  add_library(enospc_shim MODULE ${CMAKE_CURRENT_SOURCE_DIR}/enospc_shim.c)
  target_link_libraries(enospc_shim PRIVATE dl)
  add_test(NAME host.racsd_enospc
    COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_enospc.py)
  set_tests_properties(host.racsd_enospc PROPERTIES
    ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_ENOSPC_SHIM=$<TARGET_FILE:enospc_shim>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    # A hang guard only: the test is deterministic (calls are counted) but
    # starts racsd once per write of every job: 28 s idle, 207 s at load 20, and once past 300 s.
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 900)
endif()
# fault injection through racsd: random SIGKILL, client disconnects, camera stalls, disk full (docs/reliability.md)
add_test(NAME host.racsd_faults
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_faults.py)
set_tests_properties(host.racsd_faults PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_CALIB=$<TARGET_FILE:racs-calib>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 300)
if(RACS_SANITIZE)   # the planner is ~10x slower instrumented: fewer cycles, the same checks
  set_property(TEST host.racsd_faults APPEND PROPERTY ENVIRONMENT "RACS_FAULT_CYCLES=3;RACS_FAULT_KILLS=3")
endif()
# the robot port's guard (docs/security.md)
add_test(NAME host.racsd_security
  COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_security.py)
set_tests_properties(host.racsd_security PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_CALIB=$<TARGET_FILE:racs-calib>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
# a non-loopback bind across a veth pair between two network namespaces (needs root; fails, never skips)
add_test(NAME host.racsd_netns
  COMMAND ${_py} -m pytest -q -s -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_netns.py)
set_tests_properties(host.racsd_netns PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 120)
set_tests_properties(host.racsd_tcp PROPERTIES
  ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;RACS_CALIB=$<TARGET_FILE:racs-calib>;RACS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 300)

# rig: hardware through the real racsd: the firmware under simavr on a pty as the
# scanner controller, image folders rendered by hw_scene as the cameras.
if(NOT RACS_SANITIZE AND _fw_elf)
  add_executable(hw_scene ${CMAKE_CURRENT_SOURCE_DIR}/hw_scene.cpp)
  target_link_libraries(hw_scene PRIVATE racs_sim)
  target_compile_options(hw_scene PRIVATE -Wall -Wextra -Wpedantic -Werror)
  add_test(NAME host.racsd_hw
    COMMAND ${_py} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_hw.py)
  set_tests_properties(host.racsd_hw PROPERTIES
    ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;HW_SCENE=$<TARGET_FILE:hw_scene>;RACS_FW_ELF=${_fw_elf};RACS_FW_PTY=$<TARGET_FILE:fw_pty>"
    # six cycles on simavr: 52-81 s a run at load 11-17; one run beside two
    # busy loops, a demo and a build went past 300 s
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 600)
  # racsd's aravis: source end to end: GigE Vision cameras on loopback driven
  # by fw_pty's VSYNC, in a network namespace of its own (GVCP's port is fixed:
  # one camera per address, 127.0.0.1 and 127.0.0.2)
  add_test(NAME host.racsd_hw_aravis
    COMMAND unshare -n sh -c "ip link set lo up && ip addr add 127.0.0.2/8 dev lo && exec \"$0\" \"$@\"" ${_py} -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/test_racsd_hw_aravis.py)
  set_tests_properties(host.racsd_hw_aravis PROPERTIES
    ENVIRONMENT "RACSD=$<TARGET_FILE:racsd>;HW_SCENE=$<TARGET_FILE:hw_scene>;RACS_FW_ELF=${_fw_elf};RACS_FW_PTY=$<TARGET_FILE:fw_pty>;GEV_VSYNC_CAMERA=$<TARGET_FILE:gev_vsync_camera>"
    # 11-42 s a run at load 9-23; beside two busy loops (load 17-20) 441 s
    # (SGA reply past the client's then 120 s) and 674 s
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} TIMEOUT 1200)
endif()
