ibvs_add_test_binary(ibvs_pose_tests
  planar_pose_test.cpp
  homography_test.cpp
  pose_filter_test.cpp
  park_test.cpp
)
