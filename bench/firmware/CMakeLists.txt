# bench-firmware: runs the real .elf under simavr (tests/firmware/simavr_harness)
# and records vsync_to_latch_us, flash_bytes, sram_bytes, max_lossless_fps.
if(TARGET simavr_harness)
  add_executable(bench-firmware bench_firmware.c)
  target_link_libraries(bench-firmware PRIVATE racs_bench)
  target_compile_options(bench-firmware PRIVATE ${RACS_WARNINGS})
  get_property(_elf GLOBAL PROPERTY RACS_FW_ELF)
  target_compile_definitions(bench-firmware PRIVATE
    RACS_FW_HARNESS="$<TARGET_FILE:simavr_harness>" RACS_FW_ELF="${_elf}")
  add_dependencies(bench-firmware simavr_harness racs_fw_elf)
  set_target_properties(bench-firmware PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
