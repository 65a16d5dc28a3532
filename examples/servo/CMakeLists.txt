add_executable(ibvs_servo main.cpp)
target_link_libraries(ibvs_servo PRIVATE ibvs::ibvs ibvs_warnings)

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
endif()
