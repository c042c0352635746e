# The portable core of libracs (lib/libracs/src/*.c: no file system, no OS)
# must compile warning-free for the firmware's AVR and for a Cortex-M4F robot
# controller. Each cross compiler is a CTest test, so `make test` proves it.
find_program(AVR_GCC avr-gcc)
find_program(ARM_GCC arm-none-eabi-gcc)
if(NOT RACS_SANITIZE)
  set(_script ${CMAKE_CURRENT_SOURCE_DIR}/cross_compile.sh)
  add_test(NAME portable.avr COMMAND ${_script} avr ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/avr)
  add_test(NAME portable.arm COMMAND ${_script} arm ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/arm)
endif()
