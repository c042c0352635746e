# Firmware tests:
#  fw.logic  - ctl.c/settings.c/xy2.c/line.c built for the host on fake_hal.c (Check)
#  fw.sim.*  - the real racs-fw.elf (built here by firmware/Makefile) under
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
  set(_elfdir ${CMAKE_CURRENT_BINARY_DIR}/fw)
  file(GLOB _fwsrc CONFIGURE_DEPENDS ${_fw}/*.c ${_fw}/*.h
       ${PROJECT_SOURCE_DIR}/lib/libracs/src/*.c ${PROJECT_SOURCE_DIR}/lib/libracs/include/racs/*.h)
  add_custom_command(OUTPUT ${_elfdir}/racs-fw.elf
    COMMAND make -s -C ${PROJECT_SOURCE_DIR}/firmware BUILD=${_elfdir} ${_elfdir}/racs-fw.elf
    DEPENDS ${_fwsrc} ${PROJECT_SOURCE_DIR}/firmware/Makefile
    COMMENT "avr-gcc: racs-fw.elf for the simavr tests")
  add_custom_target(racs_fw_elf ALL DEPENDS ${_elfdir}/racs-fw.elf)

  add_executable(simavr_harness simavr_harness.c ${_fw}/xy2.c)
  target_include_directories(simavr_harness PRIVATE ${_fw})
  target_link_libraries(simavr_harness PRIVATE racs_static PkgConfig::SIMAVR elf m)
  target_compile_options(simavr_harness PRIVATE -Wall -Wextra -Werror)
  add_dependencies(simavr_harness racs_fw_elf)
  foreach(t size vsync30 vsync1k latch uart timeout watchdog drops limits line xy2 chaos hang)
    add_test(NAME fw.sim.${t} COMMAND simavr_harness ${_elfdir}/racs-fw.elf ${t})
  endforeach()
  set_property(GLOBAL PROPERTY RACS_FW_ELF ${_elfdir}/racs-fw.elf)
endif()
