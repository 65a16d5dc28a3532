ibvs_add_test_binary(ibvs_pose_tests
  planar_pose_test.cpp
)
