ibvs_add_test_binary(ibvs_core_tests
  kinematics_test.cpp
)
