ibvs_add_test_binary(ibvs_vision_tests
  detector_test.cpp
  renderer_test.cpp
  tracker_test.cpp
  closed_loop_test.cpp
)
