# The ATmega8 motor controller, built with avr-gcc (not the project's C++ compiler):
# ibvs_motor_controller.elf / .hex, and for the tests the same firmware at 57600 and 38400 baud.
# Clock and rate are cache variables: -DIBVS_FIRMWARE_F_CPU=16000000 -DIBVS_FIRMWARE_BAUD=38400.
find_program(IBVS_AVR_GCC avr-gcc)
find_program(IBVS_AVR_OBJCOPY avr-objcopy)
if(NOT IBVS_AVR_GCC OR NOT IBVS_AVR_OBJCOPY)
  message(FATAL_ERROR "IBVS_BUILD_FIRMWARE needs avr-gcc and avr-objcopy: "
                      "apt-get install gcc-avr binutils-avr avr-libc (or -DIBVS_BUILD_FIRMWARE=OFF)")
endif()
set(IBVS_FIRMWARE_F_CPU 8000000 CACHE STRING "The motor controller's clock [Hz]")
set(IBVS_FIRMWARE_BAUD 115200 CACHE STRING "The motor controller's UART rate")

set(_sources main.c motors.c speed_loop.c uart.c)
list(TRANSFORM _sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
file(GLOB _headers ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
list(APPEND _headers ${PROJECT_SOURCE_DIR}/include/ibvs/hal/protocol_core.h)

# ibvs_firmware(name baud): name.elf and name.hex in this build folder.
function(ibvs_firmware name baud)
  set(elf ${CMAKE_CURRENT_BINARY_DIR}/${name}.elf)
  set(hex ${CMAKE_CURRENT_BINARY_DIR}/${name}.hex)
  add_custom_command(OUTPUT ${elf} ${hex}
    COMMAND ${IBVS_AVR_GCC} -mmcu=atmega8 -std=gnu11 -Os -g -Wall -Wextra -Werror
            -ffunction-sections -fdata-sections -Wl,--gc-sections
            -DF_CPU=${IBVS_FIRMWARE_F_CPU}UL -DBAUD=${baud}UL
            -I${CMAKE_CURRENT_SOURCE_DIR} -I${PROJECT_SOURCE_DIR}/include ${_sources} -o ${elf}
    COMMAND ${IBVS_AVR_OBJCOPY} -O ihex -R .eeprom ${elf} ${hex}
    DEPENDS ${_sources} ${_headers}
    COMMENT "avr-gcc: ${name} (ATmega8, ${IBVS_FIRMWARE_F_CPU} Hz, ${baud} baud)"
    VERBATIM)
  add_custom_target(${name} ALL DEPENDS ${elf} ${hex})
endfunction()

ibvs_firmware(ibvs_motor_controller ${IBVS_FIRMWARE_BAUD})
if(IBVS_BUILD_TESTS)
  ibvs_firmware(ibvs_motor_controller_57600 57600)
  ibvs_firmware(ibvs_motor_controller_38400 38400)
endif()
set(IBVS_FIRMWARE_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)

# The board simulator (sim/avr_board.hpp): the ELF in simavr's atmega8 core with two simulated
# motors. The firmware tests and `ibvs_servo --serial avr` use it. Static libsimavr needs libelf.
find_path(IBVS_SIMAVR_INCLUDE simavr/sim_avr.h)
find_library(IBVS_SIMAVR_LIB simavr)
find_library(IBVS_ELF_LIB elf)
if(IBVS_SIMAVR_INCLUDE AND IBVS_SIMAVR_LIB AND IBVS_ELF_LIB)
  add_library(ibvs_avr_board STATIC sim/avr_board.cpp)
  target_include_directories(ibvs_avr_board PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim
                             PRIVATE ${IBVS_SIMAVR_INCLUDE})
  target_link_libraries(ibvs_avr_board PUBLIC ibvs::ibvs PRIVATE $<TARGET_NAME_IF_EXISTS:ibvs_warnings> ${IBVS_SIMAVR_LIB}
                        ${IBVS_ELF_LIB})
  target_compile_definitions(ibvs_avr_board PUBLIC
    IBVS_FIRMWARE_ELF="${CMAKE_CURRENT_BINARY_DIR}/ibvs_motor_controller.elf")
  add_dependencies(ibvs_avr_board ibvs_motor_controller)
elseif(IBVS_BUILD_TESTS)
  message(FATAL_ERROR "the firmware tests need simavr: apt-get install libsimavr-dev libelf-dev")
endif()
