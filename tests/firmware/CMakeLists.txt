# The firmware's tests: every one runs the ELF (firmware/) in simavr's atmega8 core with the
# motor models of avr_board.hpp; firmware_servo_test.cpp puts it in ibvs_servo's simulated loop
# (apps/ibvs_servo's headers). Static libsimavr needs libelf.
find_path(IBVS_SIMAVR_INCLUDE simavr/sim_avr.h)
find_library(IBVS_SIMAVR_LIB simavr)
find_library(IBVS_ELF_LIB elf)
if(NOT IBVS_SIMAVR_INCLUDE OR NOT IBVS_SIMAVR_LIB OR NOT IBVS_ELF_LIB)
  message(FATAL_ERROR "the firmware tests need simavr: apt-get install libsimavr-dev libelf-dev")
endif()
ibvs_add_test_binary(ibvs_firmware_tests avr_board.cpp firmware_test.cpp firmware_servo_test.cpp)
target_include_directories(ibvs_firmware_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps/ibvs_servo)
target_include_directories(ibvs_firmware_tests PRIVATE ${IBVS_SIMAVR_INCLUDE})
target_link_libraries(ibvs_firmware_tests PRIVATE ${IBVS_SIMAVR_LIB} ${IBVS_ELF_LIB})
target_compile_definitions(ibvs_firmware_tests PRIVATE
  IBVS_FIRMWARE_ELF="${IBVS_FIRMWARE_DIR}/ibvs_motor_controller.elf"
  IBVS_FIRMWARE_ELF_57600="${IBVS_FIRMWARE_DIR}/ibvs_motor_controller_57600.elf"
  IBVS_FIRMWARE_ELF_38400="${IBVS_FIRMWARE_DIR}/ibvs_motor_controller_38400.elf")
add_dependencies(ibvs_firmware_tests ibvs_motor_controller ibvs_motor_controller_57600
                 ibvs_motor_controller_38400)
