# Firmware tests:
#  fw.logic  - ctl.c/settings.c/xy2.c/line.c built for the host on fake_hal.c (Check)
#  fw.sim.*  - the real racs-fw.elf (firmware/CMakeLists.txt, make firmware's) under
#              libsimavr, driven by simavr_harness.c (not in the sanitizer build:
#              libsimavr itself is not instrumented and the AVR image is the same)
set(_fw ${PROJECT_SOURCE_DIR}/firmware/src)
add_executable(test_fw_logic test_fw_logic.c fake_hal.c
  ${_fw}/ctl.c ${_fw}/settings.c ${_fw}/xy2.c ${_fw}/line.c)
target_include_directories(test_fw_logic PRIVATE ${_fw} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_fw_logic PRIVATE racs_test_support)
target_compile_options(test_fw_logic PRIVATE ${RACS_WARNINGS})
add_test(NAME fw.logic COMMAND test_fw_logic)

if(NOT RACS_SANITIZE)
  find_program(AVR_GCC avr-gcc REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SIMAVR REQUIRED IMPORTED_TARGET simavr)
  get_property(_elf GLOBAL PROPERTY RACS_FW_ELF)   # firmware/CMakeLists.txt: make firmware's image
  add_executable(simavr_harness simavr_harness.c ${_fw}/xy2.c)
  target_include_directories(simavr_harness PRIVATE ${_fw})
  target_link_libraries(simavr_harness PRIVATE racs_static PkgConfig::SIMAVR elf m)
  target_compile_options(simavr_harness PRIVATE -Wall -Wextra -Werror)
  add_dependencies(simavr_harness racs_fw_elf)
  foreach(t size vsync30 vsync1k latch latch2 uart timeout watchdog drops limits line xy2 chaos hang)
    add_test(NAME fw.sim.${t} COMMAND simavr_harness ${_elf} ${t})
  endforeach()
endif()
