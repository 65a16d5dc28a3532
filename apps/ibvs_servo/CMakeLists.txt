# The program on the robot: camera → dot tracker → law → wheel limits → UART, every period.
if(IBVS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(NOT IBVS_BUILD_EXAMPLES)
  return()
endif()

# Statically linked programs run on any BeagleBone Black image whatever its glibc.
if(IBVS_STATIC_PROGRAMS)
  add_link_options(-static)
endif()
add_executable(ibvs_servo main.cpp)
target_link_libraries(ibvs_servo PRIVATE ibvs::ibvs ibvs_calibration ibvs_warnings)
# --serial avr: the ATmega8 firmware in simavr, when the firmware and its simulator are built.
if(TARGET ibvs_avr_board)
  target_link_libraries(ibvs_servo PRIVATE ibvs_avr_board)
  target_compile_definitions(ibvs_servo PRIVATE IBVS_SERVO_FIRMWARE=1)
endif()
if(IBVS_INSTALL)
  install(TARGETS ibvs_servo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES robot.ini ibvs-servo.service DESTINATION ${CMAKE_INSTALL_DATADIR}/ibvs/servo)
endif()

if(IBVS_BUILD_TESTS)
  # The program as a user runs it: the example configuration reads back, a broken one is refused
  # with its line number.
  add_test(NAME servo_print_example_config
           COMMAND ibvs_servo --config ${CMAKE_CURRENT_SOURCE_DIR}/robot.ini --print-config)
  set_tests_properties(servo_print_example_config PROPERTIES
                       PASS_REGULAR_EXPRESSION "dots = 260 180 380 180 380 300 260 300")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/broken.ini "[robot]\nwheel_radius = 0.03\nwheel_radus = 0.03\n")
  add_test(NAME servo_refuses_unknown_key
           COMMAND ibvs_servo --config ${CMAKE_CURRENT_BINARY_DIR}/broken.ini --print-config)
  set_tests_properties(servo_refuses_unknown_key PROPERTIES
                       PASS_REGULAR_EXPRESSION "broken.ini:3: unknown key 'wheel_radus' in \\[robot\\]")
  add_test(NAME servo_refuses_unknown_option COMMAND ibvs_servo --camara /dev/video0)
  set_tests_properties(servo_refuses_unknown_option PROPERTIES
                       PASS_REGULAR_EXPRESSION "unknown option '--camara'")

  # The whole loop with the simulated camera and motor controller (a pseudo-terminal): exit
  # status and output checked together by expect_run.cmake.
  set(_servo "$<TARGET_FILE:ibvs_servo>")
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "|" _emulator)
    set(_servo "${_emulator}|${_servo}")
  endif()
  set(_example ${CMAKE_CURRENT_SOURCE_DIR}/robot.ini)
  # The configurations below are written from it: configure again when it changes.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_example})
  function(ibvs_servo_test name exit regex)
    list(JOIN ARGN "|" args)
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} "-DCOMMAND=${_servo}|${args}" -DEXPECT_EXIT=${exit}
                                  "-DEXPECT_OUTPUT=${regex}" ${IBVS_SERVO_TEST_EXTRA}
                                  -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_run.cmake)
    set_tests_properties(${name} PROPERTIES LABELS servo TIMEOUT 600)
  endfunction()
  # The default law parks: judged on the true pose, under 10 mm and 1 degree off.
  ibvs_servo_test(servo_sim_reaches_the_goal 0 "ended: goal.*true pose: .*: [0-9][.][0-9] mm and 0[.][0-9]+ deg off"
                  --config ${_example} --exit-at-goal --duration 40 --quiet)
  # Through a webcam-like lens that a ROS calibration file describes: the simulated camera takes
  # its frames through it, the loop undoes it, the robot parks on the true pose.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ost.yaml
       "image_width: 640\nimage_height: 480\ncamera_name: webcam\n"
       "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, 600, 240, 0, 0, 1]\n"
       "distortion_model: plumb_bob\n"
       "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.35, 0.15, 0.001, -0.001, 0]\n"
       "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [560, 0, 320, 0, 0, 560, 240, 0, 0, 0, 1, 0]\n")
  file(READ ${_example} _text)
  string(REGEX REPLACE "\n(px|py|u0|v0|distortion_model) = [^\n]*" "" _text "${_text}")
  string(REPLACE "[camera]\n" "[camera]\ncalibration_file = ost.yaml\n" _text "${_text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/calibrated.ini "${_text}")
  ibvs_servo_test(servo_sim_parks_through_a_calibrated_lens 0 "ended: goal.*true pose: .*: [0-9][.][0-9] mm and 0[.][0-9]+ deg off"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/calibrated.ini --exit-at-goal --duration 40 --quiet)
  # The paper's law: the image error held under 1 px for 0.5 s.
  file(READ ${_example} _text)
  string(REPLACE "type = park" "type = ibvs" _text "${_text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/ibvs_law.ini "${_text}")
  ibvs_servo_test(servo_sim_ibvs_reaches_the_image_goal 0 "ended: goal.*image error: 0[.][0-9]+ px"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/ibvs_law.ini --exit-at-goal --duration 40 --quiet)
  # A park configuration without the target's layout is refused with what to do.
  string(REGEX REPLACE "\nlayout = [^\n]*" "" _text "${_text}")
  string(REPLACE "type = ibvs" "type = park" _text "${_text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/no_layout.ini "${_text}")
  ibvs_servo_test(servo_park_needs_the_layout 2 "give \\[target\\] layout"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/no_layout.ini --duration 1 --quiet)
  if(TARGET ibvs_avr_board)
    # The same run with the ATmega8 firmware, in simavr, as the motor controller.
    ibvs_servo_test(servo_avr_reaches_the_goal 0 "ended: goal.*true pose: .*: [0-9][.][0-9] mm and 0[.][0-9]+ deg off"
                    --config ${_example} --serial avr --exit-at-goal --duration 40 --quiet)
    set_tests_properties(servo_avr_reaches_the_goal PROPERTIES LABELS "servo;firmware")
  endif()
  ibvs_servo_test(servo_sim_reaches_the_goal_with_dropped_frames 0 "ended: goal"
                  --config ${_example} --exit-at-goal --duration 40 --quiet --sim-drop-frames 0.1)
  ibvs_servo_test(servo_sim_dead_controller_is_a_serial_error 1 "serial link failed: disconnected"
                  --config ${_example} --duration 5 --quiet --sim-kill-controller 1)
  # The log: a write error ends the run with status 1; it never overwrites the configuration.
  ibvs_servo_test(servo_log_write_error_is_reported 1 "cannot write the log /dev/full: No space"
                  --config ${_example} --log /dev/full --duration 5 --quiet)
  file(COPY_FILE ${_example} ${CMAKE_CURRENT_BINARY_DIR}/log_target.ini)
  ibvs_servo_test(servo_log_is_never_the_config 2 "is the configuration file"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/log_target.ini
                  --log ${CMAKE_CURRENT_BINARY_DIR}/log_target.ini --duration 1 --quiet)
  ibvs_servo_test(servo_sim_dry_run 0 "ended: duration after 2.0"
                  --config ${_example} --dry-run --duration 2 --quiet)
  ibvs_servo_test(servo_missing_camera_is_a_hardware_error 1 "cannot open camera /dev/video-ibvs-none: no_such_device"
                  --camera /dev/video-ibvs-none --dry-run)
  ibvs_servo_test(servo_not_a_camera_is_a_hardware_error 1 "cannot open camera /dev/null: not_a_capture_device"
                  --camera /dev/null --dry-run)
  ibvs_servo_test(servo_real_camera_with_simulated_controller_is_refused 2 "use --camera sim, or --dry-run"
                  --camera /dev/video0)
  # A reader that goes away (ibvs_servo | head -n 2) is no reason to die driving.
  set(IBVS_SERVO_TEST_EXTRA "-DPIPE_TO=head -n 2")
  ibvs_servo_test(servo_closed_stdout_runs_on 0 "exit 0"
                  --config ${_example} --duration 20)
  set(IBVS_SERVO_TEST_EXTRA "")
  set_tests_properties(servo_sim_dead_controller_is_a_serial_error servo_log_write_error_is_reported
                       servo_log_is_never_the_config servo_closed_stdout_runs_on
                       PROPERTIES LABELS "servo;faults")

  # The fault-injection suite: the programs run as a robot builder runs them, faults injected
  # from outside (signals, a full disk, links, hostile files), judged on the wire and the disk.
  # Native only: it starts the programs itself.
  if(NOT CMAKE_CROSSCOMPILING AND TARGET ibvs_detect_dots)
    include(GoogleTest)
    add_executable(ibvs_servo_faults tests/servo_faults_test.cpp)
    target_link_libraries(ibvs_servo_faults PRIVATE ibvs_test_support ibvs_calibration)
    target_include_directories(ibvs_servo_faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(ibvs_servo_faults PRIVATE
      IBVS_SERVO_PROGRAM="$<TARGET_FILE:ibvs_servo>"
      IBVS_DETECT_DOTS_PROGRAM="$<TARGET_FILE:ibvs_detect_dots>"
      IBVS_SERVO_EXAMPLE_CONFIG="${_example}")
    add_dependencies(ibvs_servo_faults ibvs_servo ibvs_detect_dots)
    if(TARGET ibvs_fake_v4l2)  # the fake V4L2 camera of tests/hal, preloaded into ibvs_servo
      target_compile_definitions(ibvs_servo_faults PRIVATE
        IBVS_FAKE_V4L2_LIBRARY="$<TARGET_FILE:ibvs_fake_v4l2>")
      add_dependencies(ibvs_servo_faults ibvs_fake_v4l2)
    endif()
    gtest_discover_tests(ibvs_servo_faults DISCOVERY_TIMEOUT 60 PROPERTIES LABELS faults TIMEOUT 300)
  endif()

  # --teach rewrites the target line of a copy of the example in place; the copy then reads back.
  # The simulated robot is taught at the goal, so it must see the example's dots again (260, 180)
  # ... to within 0.05 px.
  file(COPY_FILE ${_example} ${CMAKE_CURRENT_BINARY_DIR}/taught.ini)
  ibvs_servo_test(servo_teach 0 "taught: dots = (259[.]9[5-9]|260[.]0[0-4])[0-9]* (179[.]9[5-9]|180[.]0[0-4])[0-9]* (379[.]9[5-9]|380[.]0[0-4])"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/taught.ini --teach)
  set_tests_properties(servo_teach PROPERTIES FIXTURES_SETUP servo_taught)
  ibvs_servo_test(servo_taught_config_reads_back 0 "dots = [0-9.]+ [0-9.]+ [0-9.]+ [0-9.]+ [0-9.]+ [0-9.]+ [0-9.]+ [0-9.]+\n"
                  --config ${CMAKE_CURRENT_BINARY_DIR}/taught.ini --print-config)
  set_tests_properties(servo_taught_config_reads_back PROPERTIES FIXTURES_REQUIRED servo_taught)
endif()
